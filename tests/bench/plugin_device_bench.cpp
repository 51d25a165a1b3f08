// What a device costs inside the 1 kHz period: one read() and one write(), as the servo loop calls
// them, on the null device, the mouse proxy (a seqlock and an atomic) and the simulated arm behind
// dlopen (PluginDevice: two calls through the plugin's table, the finiteness checks, the clamp).

#include <benchmark/benchmark.h>

#include <memory>

#include "haptic/mouse_device.h"
#include "haptic/null_device.h"
#include "haptic/plugin_device.h"

namespace {

using namespace haptic;

void readWrite(benchmark::State& state, Device& device) {
  DeviceState s;
  const Vec3 force(0.5, -0.2, 1.0), torque(0.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(device.read(s));
    benchmark::DoNotOptimize(device.write(force, torque));
    benchmark::ClobberMemory();
  }
}

void BM_NullDevice(benchmark::State& state) {
  NullDevice device;
  readWrite(state, device);
}
BENCHMARK(BM_NullDevice);

void BM_MouseDevice(benchmark::State& state) {
  MouseProxyDevice device;
  readWrite(state, device);
}
BENCHMARK(BM_MouseDevice);

void BM_PluginSimulatedArm(benchmark::State& state) {
  PluginDevice device(SKULLCUT_SIM_ARM_PLUGIN, "tick=0.000001");  // the hand hardly moves per call
  if (device.open() != DeviceStatus::Ok) {
    state.SkipWithError(device.message().c_str());
    return;
  }
  readWrite(state, device);
}
BENCHMARK(BM_PluginSimulatedArm);

}  // namespace

BENCHMARK_MAIN();
