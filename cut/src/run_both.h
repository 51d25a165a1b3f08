#pragma once
// Private to cut/: work on a second thread, what it throws brought back to the thread that waits.

#include <exception>
#include <thread>

namespace cut::detail {

// Runs work (copied) on a thread of its own from construction on; join() waits for it and rethrows
// what it threw. Destroyed while the work still runs (the waiting thread threw meanwhile), it waits
// and drops what the work threw.
class Beside {
 public:
  template <class Work>
  explicit Beside(const Work& work)
      : thread_([this, work] {
          try {
            work();
          } catch (...) {
            failed_ = std::current_exception();
          }
        }) {}
  ~Beside() {
    if (thread_.joinable()) thread_.join();
  }
  Beside(const Beside&) = delete;
  Beside& operator=(const Beside&) = delete;
  void join() {
    thread_.join();
    if (failed_) std::rethrow_exception(failed_);
  }

 private:
  std::exception_ptr failed_;  // before thread_: set up before the work starts
  std::thread thread_;
};

// Runs first on a thread of its own and second on this one; waits for both, then rethrows what either
// threw (the first's first).
template <class First, class Second>
void runBoth(const First& first, const Second& second) {
  Beside beside(first);
  try {
    second();
  } catch (...) {
    beside.join();  // rethrows the first's, if it threw
    throw;
  }
  beside.join();
}

}  // namespace cut::detail
