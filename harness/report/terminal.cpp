#include "harness/report/terminal.h"

namespace sc {

namespace {

constexpr const char* kGreen = "\033[32m";
constexpr const char* kRed = "\033[31m";
constexpr const char* kYellow = "\033[33m";
constexpr const char* kBold = "\033[1m";
constexpr const char* kReset = "\033[0m";

const char* colour_of(const std::string& word) {
  for (const char* w : {"pass", "passed", "gate passed", "better"})
    if (word == w) return kGreen;
  for (const char* w : {"fail", "error", "flaky", "FAILED", "GATE FAILED", "port!"})
    if (word == w) return kRed;
  for (const char* w : {"FLAKY", "SURVIVED"})  // a flaky verdict, a mutant no test kills
    if (word == w) return kRed;
  for (const char* w : {"WORSE", "untested", "skipped", "missing", "n/d", "MISSING", "SKIPPED"})
    if (word == w) return kYellow;
  return nullptr;
}

}  // namespace

std::optional<ColorChoice> color_choice_named(std::string_view name) {
  if (name == "never") return ColorChoice::never;
  if (name == "always") return ColorChoice::always;
  if (name == "auto") return ColorChoice::automatic;
  return std::nullopt;
}

bool color_wanted(ColorChoice choice, bool stdout_is_terminal, const EnvLookup& env) {
  if (choice != ColorChoice::automatic) return choice == ColorChoice::always;
  if (!stdout_is_terminal) return false;
  if (const auto no = env("NO_COLOR"); no && !no->empty()) return false;
  if (const auto term = env("TERM"); term && *term == "dumb") return false;
  return true;
}

std::string TerminalStyle::verdict(const std::string& word) const {
  const char* c = color ? colour_of(word) : nullptr;
  return c ? std::string(c) + word + kReset : word;
}

std::string TerminalStyle::verdict(const std::string& word, size_t width) const {
  return verdict(word) + (word.size() < width ? std::string(width - word.size(), ' ') : std::string());
}

std::string TerminalStyle::bold(const std::string& text) const { return color ? kBold + text + kReset : text; }

std::string count_of(size_t n, const std::string& singular, const std::string& plural) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural.empty() ? singular + "s" : plural);
}

std::string pad_to(const std::string& text, size_t width) {
  return text.size() >= width ? text : text + std::string(width - text.size(), ' ');
}

}  // namespace sc
