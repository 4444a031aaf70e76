// Errors the harness reports to its users. Each carries a message meant to be read as it is:
// what failed, where, and what to do about it.
#pragma once

#include <stdexcept>
#include <string>

namespace sc {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// No usable Vulkan driver: the message says what to install.
struct NoDriverError : Error {
  using Error::Error;
};
// GLSL that does not compile: the message names the library file and line.
struct CompileError : Error {
  using Error::Error;
};
// A dispatch that did not finish within its time limit.
struct TimeoutError : Error {
  using Error::Error;
};

}  // namespace sc
