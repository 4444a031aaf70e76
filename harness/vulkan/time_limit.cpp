#include "harness/vulkan/time_limit.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>

#include "harness/core/error.h"

namespace sc {

double time_limit_seconds() {
  const char* e = std::getenv("SHADERCONF_TIMEOUT_S");
  if (!e || !*e) return 30.0;  // empty is unset, as for every SHADERCONF_ variable
  // Digits, and a fraction after a point: strtod alone also took ' 5', '0x10' and '1e1'.
  const std::string_view text(e);
  const size_t point = text.find('.');
  const auto digits = [](std::string_view d) { return !d.empty() && d.find_first_not_of("0123456789") == d.npos; };
  if (!digits(text.substr(0, point)) || (point != text.npos && !digits(text.substr(point + 1))))
    throw Error("SHADERCONF_TIMEOUT_S='" + std::string(e) + "' is not a number of seconds in (0, 86400] (digits, e.g. 30 or 2.5)");
  char* end = nullptr;
  errno = 0;
  const double t = std::strtod(e, &end);
  // At most a day: the limit becomes nanoseconds in a uint64_t for vkWaitForFences, and a
  // limit of 1e300 s would overflow that conversion (undefined behaviour).
  if (end == e || *end != '\0' || errno != 0 || !std::isfinite(t) || t <= 0 || t > 86400)
    throw Error("SHADERCONF_TIMEOUT_S='" + std::string(e) + "' is not a number of seconds in (0, 86400]");
  return t;
}

namespace {
// The deadline of the innermost TimeLimit of this thread, in steady-clock seconds; 0: none.
thread_local double active_deadline = 0;
double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

TimeLimit::TimeLimit(double seconds) : previous_deadline_(active_deadline) {
  const double deadline = steady_seconds() + seconds;
  // A nested limit never extends the outer one.
  active_deadline = previous_deadline_ > 0 ? std::min(previous_deadline_, deadline) : deadline;
}
TimeLimit::~TimeLimit() { active_deadline = previous_deadline_; }
bool TimeLimit::active() { return active_deadline > 0; }

double default_timeout_seconds() {
  if (active_deadline > 0) return std::max(0.0, active_deadline - steady_seconds());
  return time_limit_seconds();
}

}  // namespace sc
