// The run's clock: the time limit every stage checks, and the stage durations reported in
// PlanResult::timings (consecutive laps of one clock, so they add up to the total).
#pragma once

#include <chrono>
#include <map>
#include <string>

namespace tvmmp::planner {

class RunClock {
 public:
  using Clock = std::chrono::steady_clock;
  explicit RunClock(double time_limit) : t0_(Clock::now()), lap_(t0_), limit_(time_limit) {}

  double Elapsed() const { return Seconds(t0_); }
  bool OutOfTime() const { return Elapsed() > limit_; }
  double limit() const { return limit_; }
  // Adds the time since the previous lap (or the start) to stage `name`.
  void Lap(const std::string& name) {
    const Clock::time_point now = Clock::now();
    durations_[name] += std::chrono::duration<double>(now - lap_).count();
    lap_ = now;
  }
  // The durations so far with "total" (laps up to now; the time since the last lap is added to
  // `rest`).
  std::map<std::string, double> Timings(const std::string& rest) {
    Lap(rest);
    std::map<std::string, double> t = durations_;
    t["total"] = std::chrono::duration<double>(lap_ - t0_).count();
    return t;
  }

 private:
  static double Seconds(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
  Clock::time_point t0_, lap_;
  double limit_;
  std::map<std::string, double> durations_;
};

}  // namespace tvmmp::planner
