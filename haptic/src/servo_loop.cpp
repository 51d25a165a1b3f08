#include "haptic/servo_loop.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <cerrno>

namespace haptic {

namespace {

int64_t nowNs() noexcept {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void sleepUntil(int64_t ns) noexcept {
  timespec ts{time_t(ns / 1000000000), long(ns % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

inline void cpuRelax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

}  // namespace

ServoLoop::ServoLoop(ServoClient& client, ServoLoopParams params) : client_(client), params_(params) {}

ServoLoop::~ServoLoop() { stop(); }

void ServoLoop::start() {
  if (thread_.joinable()) return;
  stop_.store(false, std::memory_order_release);
  running_.store(true, std::memory_order_release);
  thread_ = std::thread([this] { run(); });
}

void ServoLoop::stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  running_.store(false, std::memory_order_release);
}

void ServoLoop::run() noexcept {
  if (params_.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(params_.cpu, &set);
    (void)pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
  }
  bool realtime = false;
  if (params_.tryRealtime) {
    sched_param sp{};
    sp.sched_priority = params_.realtimePriority;
    realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  }
  stats_.setRealtime(realtime);
  const int64_t period = int64_t(1e9 / (params_.rateHz > 0.0 ? params_.rateHz : kServoRateHz));
  const int64_t spin = int64_t(params_.spinUs * 1000.0);
  int64_t next = nowNs() + period;
  int64_t lastStart = -1;
  bool overrun = false;
  while (!stop_.load(std::memory_order_acquire)) {
    if (next - spin > nowNs()) sleepUntil(next - spin);
    while (nowNs() < next) cpuRelax();
    const int64_t start = nowNs();
    if (lastStart >= 0) stats_.recordPeriod(start - lastStart, period);
    const double dt = lastStart >= 0 ? double(start - lastStart) * 1e-9 : double(period) * 1e-9;
    lastStart = start;
    const ServoStatus status = client_.servoTick(dt, overrun);
    if (status == ServoStatus::NoDevice || status == ServoStatus::DeviceError) stats_.countDeviceError();
    const int64_t end = nowNs();
    stats_.recordCompute(end - start);
    next += period;
    overrun = end > next;
    if (overrun) {
      stats_.countOverrun();
      while (next <= end) next += period;  // skip the missed deadlines
    }
  }
}

}  // namespace haptic
