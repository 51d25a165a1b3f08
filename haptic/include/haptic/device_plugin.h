/* device_plugin.h: the plain-C interface of a haptic device plugin, the shared library a lab builds for
 * its own arm and loads with `skullcut workbench --device plugin:PATH.so` (or `skullcut bench haptics
 * --device plugin:PATH.so`). The library exports one function, skullcut_device_plugin(), returning a
 * table of five calls; skullcut checks its version, opens the arm, clamps every force to the limits the
 * plugin reports and calls read() and write() once a servo period (1 kHz) on its servo thread.
 * docs/haptics.md has a complete adapter for an arm SDK and the frame conventions.
 *
 * Contents: status codes / limits / state / the call table / the entry point.
 *
 * Units: mm, N, N/mm, N*s/mm, N*mm. Frame: skullcut's device frame, which the workbench takes as the
 * scene's, millimetre for millimetre (the position read is the point that touches the bone, the force
 * written acts there). The plugin converts its SDK's units and
 * axes and places its workspace in the scene, by a setting of its own (the scene point at the centre of
 * the workspace); docs/haptics.md shows how, and how to calibrate it.
 */
#ifndef SKULLCUT_HAPTIC_DEVICE_PLUGIN_H
#define SKULLCUT_HAPTIC_DEVICE_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The interface version. A plugin built against another version is refused at load, with both numbers
 * in the message; a change to any struct or call below increments it. `version` and `struct_size` stay
 * the first two fields of SkullcutDevicePlugin in every version, so the check is always safe. */
#define SKULLCUT_DEVICE_PLUGIN_VERSION 1u

/* The name of the one exported symbol, for dlsym(). */
#define SKULLCUT_DEVICE_PLUGIN_ENTRY "skullcut_device_plugin"

#if defined(__GNUC__)
#define SKULLCUT_DEVICE_PLUGIN_EXPORT __attribute__((visibility("default")))
#else
#define SKULLCUT_DEVICE_PLUGIN_EXPORT
#endif

/* === Status codes: what read() and write() return. */
enum {
  SKULLCUT_DEVICE_OK = 0,
  SKULLCUT_DEVICE_LOST = 1,  /* was there and is gone (unplugged, its driver stopped answering) */
  SKULLCUT_DEVICE_ERROR = 2, /* answered with an error this period; may answer OK the next */
};

/* === Limits: filled by open(), read once by skullcut, constant while open. Every value finite and
 * >= 0; a plugin that reports otherwise is refused. The servo loop scales its springs to
 * max_stiffness and max_damping and clamps every force to max_force and every torque to max_torque. */
typedef struct SkullcutDeviceLimits {
  double workspace_radius_mm;    /* [mm] reach around the centre of the workspace */
  double max_force_n;            /* [N] largest force it renders continuously (Touch: 3.3) */
  double max_stiffness_n_per_mm; /* [N/mm] largest spring it renders stably at 1 kHz */
  double max_damping_n_s_per_mm; /* [N*s/mm] largest viscosity it renders stably at 1 kHz */
  double max_torque_n_mm;        /* [N*mm]; 0 on an arm that renders force only (3-DOF output) */
  uint32_t dof;                  /* degrees of freedom sensed: 3 (position) or 6 (position, orientation) */
  uint32_t n_buttons;            /* buttons reported in SkullcutDeviceState::buttons, at most 32 */
  int renders_force;             /* 0: an input device; skullcut then sends zero force and torque */
} SkullcutDeviceLimits;

/* === State: what read() fills, in the scene's frame. */
typedef struct SkullcutDeviceState {
  double position_mm[3];      /* [mm] the stylus tip or handle centre */
  double orientation_wxyz[4]; /* unit quaternion w, x, y, z of the stylus; 1, 0, 0, 0 when dof is 3 */
  uint32_t buttons;           /* bit i set while button i is held; bit 0 grabs */
} SkullcutDeviceState;

/* === The call table. open() and close() run on the app's thread, before the servo loop starts and
 * after it has stopped; read() and write() run on the servo thread, once a period, and must neither
 * block, nor allocate, nor take a lock another thread may hold, nor take more than a few microseconds.
 * skullcut never calls anything after close(), and calls read() and write() only between them. */
typedef struct SkullcutDevicePlugin {
  uint32_t version;     /* SKULLCUT_DEVICE_PLUGIN_VERSION the plugin was built with */
  uint32_t struct_size; /* sizeof(SkullcutDevicePlugin) */
  const char* name;     /* what the arm is, for the status line: "3D Systems Touch (OpenHaptics)" */

  /* Opens the arm. config: the text of $SKULLCUT_PLUGIN_CONFIG ("" when unset), the plugin's own
   * settings. Fills *limits and returns a handle, or returns NULL and writes a one-line reason into
   * error (error_size bytes, NUL-terminated) when there is no arm or it cannot start. */
  void* (*open)(const char* config, SkullcutDeviceLimits* limits, char* error, size_t error_size);
  /* The latest pose and buttons. On a status other than SKULLCUT_DEVICE_OK skullcut keeps the last
   * good state and sends zero force that period. A NaN or infinity is treated as an error. */
  int (*read)(void* handle, SkullcutDeviceState* state);
  /* The force [N] and torque [N*mm] to render, in the scene's frame, finite and within the limits. */
  int (*write)(void* handle, const double force_n[3], const double torque_n_mm[3]);
  /* Stops the force and releases the arm; the handle is not used again. */
  void (*close)(void* handle);
} SkullcutDevicePlugin;

/* === The entry point every plugin exports (SKULLCUT_DEVICE_PLUGIN_ENTRY). It returns a table that
 * lives as long as the library is loaded, and does nothing else (open() does the work). */
typedef const SkullcutDevicePlugin* (*SkullcutDevicePluginEntry)(void);
SKULLCUT_DEVICE_PLUGIN_EXPORT const SkullcutDevicePlugin* skullcut_device_plugin(void);

#ifdef __cplusplus
}
#endif

#endif /* SKULLCUT_HAPTIC_DEVICE_PLUGIN_H */
