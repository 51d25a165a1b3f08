/* What the simulated arm (sim_arm_plugin.c) counts, for the tests: they dlopen the plugin themselves,
 * which keeps it loaded after skullcut's PluginDevice has closed and unloaded it, and read this through
 * skullcut_sim_arm_counters(). Reset by each open() except `opens`. */
#ifndef SKULLCUT_TESTS_SIM_ARM_COUNTERS_H
#define SKULLCUT_TESTS_SIM_ARM_COUNTERS_H

#include <stdint.h>

typedef struct SimArmCounters {
  uint64_t opens, closes, reads, writes;
  uint64_t calls_after_close;                /* read, write or close while the arm is not open */
  uint64_t failed_reads;                     /* answered with an error status or a NaN position, on purpose */
  uint64_t writes_after_failed_read;         /* writes in a period whose read failed */
  uint64_t nonzero_writes_after_failed_read; /* of those, with a force or torque other than zero */
  uint64_t nonfinite_writes;                 /* writes holding NaN or infinity */
  double max_force_n, max_torque_n_mm;       /* the largest |force| [N] and |torque| [N*mm] written */
  double position_mm[3];                     /* the stylus at the last read [mm] */
  double time_s;                             /* simulated time at the last read [s] */
} SimArmCounters;

#define SKULLCUT_SIM_ARM_COUNTERS "skullcut_sim_arm_counters"
typedef const SimArmCounters* (*SimArmCountersFunction)(void);

#endif
