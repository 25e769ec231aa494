#pragma once
// Termination conditions are objects passed to solve() (style lesson 6), never literals inside planners.

#include <chrono>
#include <cstdint>
#include <limits>

namespace sarbench::planners {

enum class StopReason { kNone, kDeadline, kBudget };

/// A wall-clock deadline and/or a budget of expansions (or iterations, for other planners).
class Termination {
 public:
  using Clock = std::chrono::steady_clock;

  /// Never stops.
  Termination() = default;
  static Termination after_seconds(double seconds) {
    Termination t;
    t.set_time_limit(seconds);
    return t;
  }
  static Termination after_expansions(std::int64_t n) {
    Termination t;
    t.budget_ = n;
    return t;
  }
  /// Adds a time limit counted from now (seconds <= 0 or infinite means none).
  Termination& set_time_limit(double seconds) {
    if (seconds > 0 && seconds < 1e12) {
      deadline_ =
          Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
      has_deadline_ = true;
      time_limit_s_ = seconds;
    }
    return *this;
  }
  Termination& set_budget(std::int64_t n) {
    budget_ = n;
    return *this;
  }

  /// Checks the budget against `spent` units of work, and the clock. Cheap enough to call every few
  /// hundred expansions.
  StopReason check(std::int64_t spent) const {
    if (spent >= budget_) return StopReason::kBudget;
    if (has_deadline_ && Clock::now() >= deadline_) return StopReason::kDeadline;
    return StopReason::kNone;
  }
  bool has_deadline() const { return has_deadline_; }
  double time_limit_seconds() const {
    return has_deadline_ ? time_limit_s_ : std::numeric_limits<double>::infinity();
  }
  std::int64_t budget() const { return budget_; }
  /// Seconds left before the deadline (infinity without one; may be negative).
  double seconds_left() const {
    if (!has_deadline_) return std::numeric_limits<double>::infinity();
    return std::chrono::duration<double>(deadline_ - Clock::now()).count();
  }

 private:
  Clock::time_point deadline_{};
  bool has_deadline_ = false;
  double time_limit_s_ = 0.0;
  std::int64_t budget_ = std::numeric_limits<std::int64_t>::max();
};

}  // namespace sarbench::planners
