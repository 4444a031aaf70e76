// The time limit of the dispatches of one function under test, shared by every kind of kernel.
#pragma once

namespace sc {

// The time limit of one function under test: SHADERCONF_TIMEOUT_S seconds, else (unset or
// empty) 30 s. A value that is not a number of seconds in (0, 86400] throws sc::Error naming
// the variable (a typo must not silently give the default).
double time_limit_seconds();

// While a TimeLimit lives, every dispatch of this thread shares its one deadline: a function
// that dispatches many chunks (or a scene function that dispatches many kernels) gets
// `seconds` in all, not per dispatch. A loop that lavapipe ends after 65,535 iterations would
// otherwise finish each chunk within a per-chunk limit and pass, only slower.
class TimeLimit {
 public:
  explicit TimeLimit(double seconds);
  ~TimeLimit();
  TimeLimit(const TimeLimit&) = delete;
  TimeLimit& operator=(const TimeLimit&) = delete;
  static bool active();

 private:
  double previous_deadline_;
};

// How long a dispatch may wait now: what is left of the active TimeLimit (at least 0), else
// time_limit_seconds().
double default_timeout_seconds();

}  // namespace sc
