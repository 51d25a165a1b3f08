/* skullcut_touch_plugin.so: a 3D Systems Touch (Phantom Omni, Touch X, Phantom Premium) through the
 * OpenHaptics HD API, behind haptic/device_plugin.h. Built only where OpenHaptics is installed.
 * OpenHaptics runs its own 1 kHz scheduler thread and allows HD calls only there, so the callback
 * below reads the arm and renders the force, and skullcut's read() and write() exchange the latest
 * values with it through C11 atomics: neither thread ever waits for the other. If skullcut stops
 * writing for kWatchdogTicks scheduler ticks the callback renders zero force.
 * Frames: OpenHaptics gives mm with x right, y up, z toward the user; the scene (the CT's frame) has
 * z up and y away from the user, so (x, y, z)_hd -> (x, -z, y)_scene, a 90 degree turn about x, and
 * the force goes back by the inverse. Config ($SKULLCUT_PLUGIN_CONFIG):
 *   device=NAME       the OpenHaptics device name (default: the default device)
 *   origin=X,Y,Z      [mm] the scene point at the centre of the arm's usable workspace */
#include <HD/hd.h>
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>

#include "haptic/device_plugin.h"

enum { kWatchdogTicks = 10 };

typedef struct Touch {
  HHD hhd;
  HDSchedulerHandle callback;
  double origin[3], centre[3]; /* [mm] scene point at the workspace centre; that centre in HD coords */
  _Atomic unsigned seq;        /* pose seqlock: odd while the callback writes */
  _Atomic double pose[7];      /* scene frame: x y z [mm], w x y z */
  _Atomic unsigned buttons;
  _Atomic double force[3];        /* [N] scene frame, from write() */
  _Atomic unsigned long writes;   /* write() count, for the watchdog */
  _Atomic int failed;             /* the callback saw a device error and stopped */
  unsigned long lastWrites, idle; /* the callback's own: ticks since write() was last called */
} Touch;

static Touch touch;

/* Rotation matrix (row-major) to a unit quaternion w x y z. */
static void toQuaternion(const double r[3][3], double q[4]) {
  const double t = r[0][0] + r[1][1] + r[2][2];
  if (t > 0.0) {
    const double s = 2.0 * sqrt(1.0 + t);
    q[0] = 0.25 * s, q[1] = (r[2][1] - r[1][2]) / s, q[2] = (r[0][2] - r[2][0]) / s, q[3] = (r[1][0] - r[0][1]) / s;
  } else {
    int i = r[1][1] > r[0][0] ? 1 : 0;
    if (r[2][2] > r[i][i]) i = 2;
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const double s = 2.0 * sqrt(1.0 + r[i][i] - r[j][j] - r[k][k]);
    q[0] = (r[k][j] - r[j][k]) / s, q[1 + i] = 0.25 * s, q[1 + j] = (r[j][i] + r[i][j]) / s,
    q[1 + k] = (r[k][i] + r[i][k]) / s;
  }
}

static HDCallbackCode HDCALLBACK servo(void* data) {
  Touch* t = (Touch*)data;
  HDdouble m[16], f[3] = {0.0, 0.0, 0.0};
  HDint b = 0;
  hdBeginFrame(t->hhd);
  hdGetDoublev(HD_CURRENT_TRANSFORM, m); /* column-major; translation in m[12..14], mm */
  hdGetIntegerv(HD_CURRENT_BUTTONS, &b);
  /* Scene = C * HD with C: x -> x, y -> -z, z -> y; the stylus turn is C R C^T. */
  const double p[3] = {m[12] - t->centre[0], m[13] - t->centre[1], m[14] - t->centre[2]};
  double r[3][3], q[4];
  const int row[3] = {0, 2, 1};
  const double sign[3] = {1.0, -1.0, 1.0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i][j] = sign[i] * sign[j] * m[4 * row[j] + row[i]];
  toQuaternion(r, q);
  atomic_fetch_add_explicit(&t->seq, 1, memory_order_acq_rel);
  atomic_store_explicit(&t->pose[0], t->origin[0] + p[0], memory_order_relaxed);
  atomic_store_explicit(&t->pose[1], t->origin[1] - p[2], memory_order_relaxed);
  atomic_store_explicit(&t->pose[2], t->origin[2] + p[1], memory_order_relaxed);
  for (int i = 0; i < 4; ++i) atomic_store_explicit(&t->pose[3 + i], q[i], memory_order_relaxed);
  atomic_store_explicit(&t->buttons, (unsigned)b, memory_order_relaxed);
  atomic_fetch_add_explicit(&t->seq, 1, memory_order_release);
  const unsigned long writes = atomic_load_explicit(&t->writes, memory_order_acquire);
  t->idle = writes == t->lastWrites ? t->idle + 1 : 0;
  t->lastWrites = writes;
  if (t->idle < kWatchdogTicks) { /* back to HD axes: x -> x, y -> z, z -> -y */
    f[0] = atomic_load_explicit(&t->force[0], memory_order_relaxed);
    f[1] = atomic_load_explicit(&t->force[2], memory_order_relaxed);
    f[2] = -atomic_load_explicit(&t->force[1], memory_order_relaxed);
  }
  hdSetDoublev(HD_CURRENT_FORCE, f);
  hdEndFrame(t->hhd);
  if (HD_DEVICE_ERROR(hdGetError())) {
    atomic_store(&t->failed, 1);
    return HD_CALLBACK_DONE;
  }
  return HD_CALLBACK_CONTINUE;
}

static void* touchOpen(const char* config, SkullcutDeviceLimits* limits, char* error, size_t error_size) {
  char name[128] = "";
  const char* d = config ? strstr(config, "device=") : NULL;
  const char* o = config ? strstr(config, "origin=") : NULL;
  memset(&touch, 0, sizeof(touch));
  if (d) sscanf(d + 7, "%127[^ ;]", name);
  if (o && sscanf(o + 7, "%lf,%lf,%lf", &touch.origin[0], &touch.origin[1], &touch.origin[2]) != 3) {
    snprintf(error, error_size, "origin wants X,Y,Z in mm");
    return NULL;
  }
  touch.hhd = hdInitDevice(name[0] ? name : HD_DEFAULT_DEVICE);
  HDErrorInfo e = hdGetError();
  if (HD_DEVICE_ERROR(e)) {
    snprintf(error, error_size, "no Touch '%s' (OpenHaptics: %s)", name[0] ? name : "default device",
             hdGetErrorString(e.errorCode));
    return NULL;
  }
  HDdouble box[6], force, stiffness, damping;
  hdGetDoublev(HD_USABLE_WORKSPACE_DIMENSIONS, box);  /* min x y z, max x y z [mm] */
  hdGetDoublev(HD_NOMINAL_MAX_FORCE, &force);         /* [N] 3.3 on a Touch */
  hdGetDoublev(HD_NOMINAL_MAX_STIFFNESS, &stiffness); /* [N/mm] */
  hdGetDoublev(HD_NOMINAL_MAX_DAMPING, &damping);     /* [N*s/mm] */
  double reach = 1e9;
  for (int i = 0; i < 3; ++i) {
    touch.centre[i] = 0.5 * (box[i] + box[3 + i]);
    reach = fmin(reach, 0.5 * (box[3 + i] - box[i]));
  }
  *limits = (SkullcutDeviceLimits){reach, force, stiffness, damping, 0.0, 6, 2, 1};
  hdEnable(HD_FORCE_OUTPUT);
  touch.callback = hdScheduleAsynchronous(servo, &touch, HD_MAX_SCHEDULER_PRIORITY);
  hdStartScheduler();
  e = hdGetError();
  if (HD_DEVICE_ERROR(e)) {
    snprintf(error, error_size, "OpenHaptics scheduler: %s", hdGetErrorString(e.errorCode));
    hdDisableDevice(touch.hhd);
    return NULL;
  }
  return &touch;
}

static int touchRead(void* handle, SkullcutDeviceState* state) {
  Touch* t = (Touch*)handle;
  if (atomic_load(&t->failed)) return SKULLCUT_DEVICE_LOST;
  for (int tries = 0; tries < 4; ++tries) { /* the callback takes microseconds: a retry or two at most */
    const unsigned s0 = atomic_load_explicit(&t->seq, memory_order_acquire);
    double v[7];
    for (int i = 0; i < 7; ++i) v[i] = atomic_load_explicit(&t->pose[i], memory_order_relaxed);
    const unsigned buttons = atomic_load_explicit(&t->buttons, memory_order_relaxed);
    atomic_thread_fence(memory_order_acquire);
    if (s0 % 2 || atomic_load_explicit(&t->seq, memory_order_relaxed) != s0) continue;
    memcpy(state->position_mm, v, sizeof(state->position_mm));
    memcpy(state->orientation_wxyz, v + 3, sizeof(state->orientation_wxyz));
    state->buttons = buttons;
    return SKULLCUT_DEVICE_OK;
  }
  return SKULLCUT_DEVICE_ERROR; /* no consistent pose this period: skullcut sends zero force */
}

static int touchWrite(void* handle, const double force_n[3], const double torque_n_mm[3]) {
  Touch* t = (Touch*)handle;
  (void)torque_n_mm; /* a Touch renders force only (max_torque_n_mm is 0) */
  for (int i = 0; i < 3; ++i) atomic_store_explicit(&t->force[i], force_n[i], memory_order_relaxed);
  atomic_fetch_add_explicit(&t->writes, 1, memory_order_release);
  return atomic_load(&t->failed) ? SKULLCUT_DEVICE_LOST : SKULLCUT_DEVICE_OK;
}

static void touchClose(void* handle) {
  Touch* t = (Touch*)handle;
  hdStopScheduler();
  hdUnschedule(t->callback);
  hdDisableDevice(t->hhd);
}

static const SkullcutDevicePlugin kPlugin = {SKULLCUT_DEVICE_PLUGIN_VERSION,
                                             sizeof(SkullcutDevicePlugin),
                                             "3D Systems Touch (OpenHaptics)",
                                             touchOpen,
                                             touchRead,
                                             touchWrite,
                                             touchClose};

const SkullcutDevicePlugin* skullcut_device_plugin(void) { return &kPlugin; }
