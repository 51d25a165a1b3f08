/* skullcut_sim_arm_plugin.so: a simulated force-feedback arm behind haptic/device_plugin.h, for the tests
 * and `skullcut bench haptics --device plugin:...`. The stylus, a mass [kg], is held by a scripted hand
 * through a spring-damper (the grip); the force skullcut writes acts on the stylus, so a rendered
 * contact pushes it back against the hand. The hand sweeps from `from` to `to` and back, (1 - cos)/2
 * over `period` seconds. Time advances by `tick` seconds on every read, whatever the wall clock says,
 * so a test is deterministic. The limits are those of a 3D Systems Touch (3.3 N, 1.0 N/mm).
 * Config ($SKULLCUT_PLUGIN_CONFIG or PluginDevice's), "key=value" separated by spaces or ';':
 *   from=X,Y,Z to=X,Y,Z [mm]  period=S  tick=S  mass=KG  grip=N/MM  grip_damping=N*S/MM  buttons=MASK
 *   fail_read_at=S   read answers read_status (lost or error) from simulated time S on,
 *   fail_read_for=S  for S seconds (default: for ever)
 *   nan_at=S         read gives a NaN position from S on
 *   fail_open=WORD   open() refuses, with WORD in the reason;  nan_limits=1  reports a NaN max force
 * It counts every call (sim_arm_counters.h), calls after close() included. One arm per process. */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "haptic/device_plugin.h"
#include "sim_arm_counters.h"

typedef struct SimArm {
  int open;
  double from[3], to[3], period, tick, mass, grip, grip_damping;
  double fail_read_at, fail_read_for, nan_at;
  int read_status, nan_limits;
  uint32_t buttons;
  double t, x[3], v[3], force[3]; /* [s], [mm], [mm/s], [N] */
  int last_read_failed;
} SimArm;

static SimArm arm;
static SimArmCounters counters;
static const double kPi = 3.14159265358979323846;

static void defaults(SimArm* a) {
  memset(a, 0, sizeof(*a));
  a->from[2] = 20.0, a->to[2] = -20.0;
  a->period = 2.0, a->tick = 0.001;
  a->mass = 0.05, a->grip = 0.5, a->grip_damping = 0.004; /* a light hand: 100 rad/s, damping ratio 0.4 */
  a->fail_read_at = a->fail_read_for = a->nan_at = INFINITY;
  a->read_status = SKULLCUT_DEVICE_LOST;
}

/* Parses "key=value" pairs; returns 0 and names the first bad one in error. */
static int parse(const char* config, SimArm* a, char* error, size_t error_size) {
  char text[1024];
  snprintf(text, sizeof(text), "%s", config ? config : "");
  for (char *save = NULL, *item = strtok_r(text, " ;", &save); item; item = strtok_r(NULL, " ;", &save)) {
    char* value = strchr(item, '=');
    if (!value) goto bad;
    *value++ = '\0';
    if (!strcmp(item, "from") || !strcmp(item, "to")) {
      double* p = !strcmp(item, "from") ? a->from : a->to;
      if (sscanf(value, "%lf,%lf,%lf", &p[0], &p[1], &p[2]) != 3) goto bad;
    } else if (!strcmp(item, "read_status")) {
      if (!strcmp(value, "lost"))
        a->read_status = SKULLCUT_DEVICE_LOST;
      else if (!strcmp(value, "error"))
        a->read_status = SKULLCUT_DEVICE_ERROR;
      else
        goto bad;
    } else if (!strcmp(item, "fail_open")) {
      snprintf(error, error_size, "sim arm: asked to fail (%s)", value);
      return 0;
    } else {
      char* end = NULL;
      const double v = strtod(value, &end);
      if (end == value || *end) goto bad;
      if (!strcmp(item, "period"))
        a->period = v;
      else if (!strcmp(item, "tick"))
        a->tick = v;
      else if (!strcmp(item, "mass"))
        a->mass = v;
      else if (!strcmp(item, "grip"))
        a->grip = v;
      else if (!strcmp(item, "grip_damping"))
        a->grip_damping = v;
      else if (!strcmp(item, "buttons"))
        a->buttons = (uint32_t)v;
      else if (!strcmp(item, "fail_read_at"))
        a->fail_read_at = v;
      else if (!strcmp(item, "fail_read_for"))
        a->fail_read_for = v;
      else if (!strcmp(item, "nan_at"))
        a->nan_at = v;
      else if (!strcmp(item, "nan_limits"))
        a->nan_limits = v != 0.0;
      else
        goto bad;
    }
    continue;
  bad:
    snprintf(error, error_size, "sim arm: cannot read config item '%s'", item);
    return 0;
  }
  if (!(a->period > 0.0 && a->tick > 0.0 && a->mass > 0.0 && a->grip >= 0.0 && a->grip_damping >= 0.0)) {
    snprintf(error, error_size, "sim arm: period, tick and mass must be > 0, grip and grip_damping >= 0");
    return 0;
  }
  return 1;
}

/* The hand's position [mm] and velocity [mm/s] at time t [s]. */
static void hand(const SimArm* a, double t, double h[3], double hv[3]) {
  const double w = 2.0 * kPi / a->period, s = 0.5 * (1.0 - cos(w * t)), ds = 0.5 * w * sin(w * t);
  for (int i = 0; i < 3; ++i) h[i] = a->from[i] + s * (a->to[i] - a->from[i]), hv[i] = ds * (a->to[i] - a->from[i]);
}

static void* simOpen(const char* config, SkullcutDeviceLimits* limits, char* error, size_t error_size) {
  if (arm.open) {
    snprintf(error, error_size, "sim arm: already open (one arm per process)");
    return NULL;
  }
  SimArm a;
  defaults(&a);
  if (!parse(config, &a, error, error_size)) return NULL;
  const uint64_t opens = counters.opens;
  memset(&counters, 0, sizeof(counters));
  counters.opens = opens + 1;
  arm = a;
  double hv[3];
  hand(&arm, 0.0, arm.x, hv);
  arm.open = 1;
  arm.last_read_failed = 1;
  limits->workspace_radius_mm = 80.0; /* Touch: 160 x 120 x 70 mm usable */
  limits->max_force_n = arm.nan_limits ? NAN : 3.3;
  limits->max_stiffness_n_per_mm = 1.0;
  limits->max_damping_n_s_per_mm = 0.005;
  limits->max_torque_n_mm = 0.0;
  limits->dof = 6;
  limits->n_buttons = 2;
  limits->renders_force = 1;
  return &arm;
}

static int simRead(void* handle, SkullcutDeviceState* state) {
  SimArm* a = (SimArm*)handle;
  ++counters.reads;
  if (!a->open) {
    ++counters.calls_after_close;
    return SKULLCUT_DEVICE_ERROR;
  }
  /* One tick of the stylus: semi-implicit Euler; N/kg is m/s^2, 1000 mm/s^2. */
  a->t += a->tick;
  double h[3], hv[3];
  hand(a, a->t, h, hv);
  for (int i = 0; i < 3; ++i) {
    const double f = a->grip * (h[i] - a->x[i]) + a->grip_damping * (hv[i] - a->v[i]) + a->force[i];
    a->v[i] += 1000.0 * f / a->mass * a->tick;
    a->x[i] += a->v[i] * a->tick;
    counters.position_mm[i] = a->x[i];
  }
  counters.time_s = a->t;
  const int failing = a->t >= a->fail_read_at && a->t < a->fail_read_at + a->fail_read_for;
  a->last_read_failed = failing || a->t >= a->nan_at;
  if (a->last_read_failed) ++counters.failed_reads;
  if (failing) return a->read_status;
  for (int i = 0; i < 3; ++i) state->position_mm[i] = a->t >= a->nan_at ? NAN : a->x[i];
  state->orientation_wxyz[0] = 1.0;
  state->orientation_wxyz[1] = state->orientation_wxyz[2] = state->orientation_wxyz[3] = 0.0;
  state->buttons = a->buttons;
  return SKULLCUT_DEVICE_OK;
}

static int simWrite(void* handle, const double force_n[3], const double torque_n_mm[3]) {
  SimArm* a = (SimArm*)handle;
  ++counters.writes;
  if (!a->open) {
    ++counters.calls_after_close;
    return SKULLCUT_DEVICE_ERROR;
  }
  double f2 = 0.0, t2 = 0.0;
  for (int i = 0; i < 3; ++i) f2 += force_n[i] * force_n[i], t2 += torque_n_mm[i] * torque_n_mm[i];
  if (!isfinite(f2) || !isfinite(t2)) {
    ++counters.nonfinite_writes;
    a->force[0] = a->force[1] = a->force[2] = 0.0;
    return SKULLCUT_DEVICE_ERROR;
  }
  if (sqrt(f2) > counters.max_force_n) counters.max_force_n = sqrt(f2);
  if (sqrt(t2) > counters.max_torque_n_mm) counters.max_torque_n_mm = sqrt(t2);
  if (a->last_read_failed) {
    ++counters.writes_after_failed_read;
    if (f2 > 0.0 || t2 > 0.0) ++counters.nonzero_writes_after_failed_read;
  }
  for (int i = 0; i < 3; ++i) a->force[i] = force_n[i];
  return SKULLCUT_DEVICE_OK;
}

static void simClose(void* handle) {
  SimArm* a = (SimArm*)handle;
  if (!a->open) {
    ++counters.calls_after_close;
    return;
  }
  a->open = 0;
  ++counters.closes;
}

static const SkullcutDevicePlugin kPlugin = {SKULLCUT_DEVICE_PLUGIN_VERSION,
                                             sizeof(SkullcutDevicePlugin),
                                             "simulated Touch",
                                             simOpen,
                                             simRead,
                                             simWrite,
                                             simClose};

const SkullcutDevicePlugin* skullcut_device_plugin(void) { return &kPlugin; }

SKULLCUT_DEVICE_PLUGIN_EXPORT const SimArmCounters* skullcut_sim_arm_counters(void) { return &counters; }
