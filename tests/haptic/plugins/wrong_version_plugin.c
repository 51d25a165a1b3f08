/* A plugin built for another interface version: skullcut must refuse it before calling anything. Its
 * calls abort, so a host that called one would crash the test. */
#include <stdlib.h>

#include "haptic/device_plugin.h"

static void* wrongOpen(const char* config, SkullcutDeviceLimits* limits, char* error, size_t error_size) {
  (void)config, (void)limits, (void)error, (void)error_size;
  abort();
}
static int wrongRead(void* handle, SkullcutDeviceState* state) {
  (void)handle, (void)state;
  abort();
}
static int wrongWrite(void* handle, const double force_n[3], const double torque_n_mm[3]) {
  (void)handle, (void)force_n, (void)torque_n_mm;
  abort();
}
static void wrongClose(void* handle) {
  (void)handle;
  abort();
}

static const SkullcutDevicePlugin kPlugin = {SKULLCUT_DEVICE_PLUGIN_VERSION + 1,
                                             sizeof(SkullcutDevicePlugin),
                                             "from the future",
                                             wrongOpen,
                                             wrongRead,
                                             wrongWrite,
                                             wrongClose};

const SkullcutDevicePlugin* skullcut_device_plugin(void) { return &kPlugin; }
