#include "haptic/servo_loop.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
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

ServoLoopParams recommendedServoParams() {
  ServoLoopParams p;
  cpu_set_t allowed;
  if (sched_getaffinity(0, sizeof(allowed), &allowed) == 0 && CPU_COUNT(&allowed) >= 2)
    for (int c = CPU_SETSIZE - 1; c >= 0; --c)
      if (CPU_ISSET(c, &allowed)) {
        p.cpu = c;
        break;
      }
  return p;
}

ServoLoopParams servoParamsFor(const DeviceInfo& device) {
  if (device.maxForce > 0.0) return recommendedServoParams();
  ServoLoopParams p;
  p.wait = ServoLoopParams::Wait::Sleep;
  p.rateHz = kSleepingServoRateHz;
  return p;
}

const char* toString(ServoLoopParams::Wait wait) {
  switch (wait) {
    case ServoLoopParams::Wait::SleepThenSpin: return "sleep then spin";
    case ServoLoopParams::Wait::BusyWait: return "busy wait";
    case ServoLoopParams::Wait::Sleep: return "sleep";
  }
  return "?";
}

bool keepCurrentThreadOffCpu(int cpu) {
  if (cpu < 0 || cpu >= CPU_SETSIZE) return false;
  cpu_set_t set;
  if (pthread_getaffinity_np(pthread_self(), sizeof(set), &set) != 0) return false;
  CPU_CLR(cpu, &set);
  if (CPU_COUNT(&set) == 0) return false;
  return pthread_setaffinity_np(pthread_self(), sizeof(set), &set) == 0;
}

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
  (void)pthread_setname_np(pthread_self(), "skullcut-servo");  // how top and /proc/PID/task name it
  int pinned = -1;
  if (params_.cpu >= 0 && params_.cpu < CPU_SETSIZE) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(params_.cpu, &set);
    if (pthread_setaffinity_np(pthread_self(), sizeof(set), &set) == 0) pinned = params_.cpu;
  }
  if (params_.timerSlack1ns) (void)prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  const bool locked = params_.lockMemory && mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  bool realtime = false;
  if (params_.tryRealtime) {
    sched_param sp{};
    sp.sched_priority = params_.realtimePriority;
    realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  }
  stats_.setSetup(realtime, pinned, locked);
  const bool busy = params_.wait == ServoLoopParams::Wait::BusyWait;
  const int64_t period = int64_t(1e9 / (params_.rateHz > 0.0 ? params_.rateHz : kServoRateHz));
  const int64_t spin = params_.wait == ServoLoopParams::Wait::Sleep ? 0 : int64_t(params_.spinUs * 1000.0);
  int64_t next = nowNs() + period;
  if (params_.phaseUs >= 0.0) {  // the next whole millisecond but one, plus the phase
    const int64_t ms = 1000000, phase = int64_t(params_.phaseUs * 1000.0) % ms;
    next = (nowNs() / ms + 1) * ms + phase;
    if (next - nowNs() < period / 2) next += ms;
  }
  int64_t lastStart = -1;
  bool overrun = false;
  while (!stop_.load(std::memory_order_acquire)) {
    if (!busy && next - spin > nowNs()) {
      sleepUntil(next - spin);
      stats_.recordWake(nowNs() - (next - spin));
    }
    // The spin; its longest gap between two clock reads is time the thread did not run although it was
    // the one running (an interrupt, or the hypervisor running something else on this vCPU).
    int64_t gap = 0;
    for (int64_t prev = nowNs(), t = prev; t < next; prev = t, t = nowNs()) {
      if (t - prev > gap) gap = t - prev;
      cpuRelax();
    }
    const int64_t start = nowNs();
    stats_.recordSpinGap(gap);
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
