#pragma once
// Time behind a small interface, so the job state machine can be tested without waiting.
#include <atomic>

namespace soilsweep::scheduler {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now_s() const = 0;  // unix seconds (stored in the database)
};

class SystemClock final : public Clock {
 public:
  double now_s() const override;
};

// A clock that only moves when a test says so.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(double t0 = 1.7e9) : t_(t0) {}
  double now_s() const override { return t_.load(); }
  void advance(double dt) { t_.store(t_.load() + dt); }

 private:
  std::atomic<double> t_;
};

}  // namespace soilsweep::scheduler
