// ManualClockEnv: an Env (core/io/env.h) whose clock only moves when the test says so, over
// the real file system. Code waiting on it with WaitUntil wakes when the test Advance()s the
// clock past its time point (or its condition comes true), so deadline, delay and quiet-time
// logic is tested without sleeping and without depending on how fast the machine is.
//
// Waiters re-check their condition and the clock every millisecond of real time (the clock's
// Advance() cannot reach the waiter's condition variable under the waiter's mutex), so a
// wake-up after Advance() takes at most about a millisecond; no decision depends on that.
#pragma once

#include <atomic>
#include <chrono>

#include "core/io/env.h"

namespace scat::testing {

class ManualClockEnv : public EnvWrapper {
 public:
  // Starts at an arbitrary fixed point far from the epoch (so "now - 1 h" is valid).
  ManualClockEnv() : EnvWrapper(Env::Default()), now_(Clock::time_point(std::chrono::hours(24 * 365))) {}

  void Advance(Clock::duration d) { now_.store(now_.load() + d); }

  Clock::time_point Now() override { return now_.load(); }
  bool WaitUntil(std::condition_variable& cv, std::unique_lock<std::mutex>& lock, Clock::time_point until,
                 const std::function<bool()>& done) override {
    while (!done()) {
      if (Now() >= until) return false;
      cv.wait_for(lock, std::chrono::milliseconds(1));
    }
    return true;
  }

 private:
  std::atomic<Clock::time_point> now_;
};

}  // namespace scat::testing
