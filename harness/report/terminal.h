// What the terminal shows beyond plain text: colour for verdicts, as a reader scanning a table
// of 50 functions finds the one red word, and counts with their plurals. Only ever for a
// terminal: the documents a run or a gate writes (results, JUnit, Markdown, the history, the
// dashboard) are made without a style and never hold an escape code, whatever --color says.
//
// --color=never|always|auto (auto: the default). auto colours where standard output is a
// terminal, NO_COLOR is unset or empty (https://no-color.org: any non-empty value turns colour
// off) and TERM is not "dumb". A command-line choice overrides NO_COLOR, as no-color.org asks:
// --color=always colours a pipe (`| less -R`) with NO_COLOR set.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "harness/report/code_host.h"  // EnvLookup

namespace sc {

enum class ColorChoice { never, always, automatic };
// "never", "always", "auto"; none for anything else.
std::optional<ColorChoice> color_choice_named(std::string_view name);
// Whether to colour: the choice, whether standard output is a terminal, the environment
// (NO_COLOR, TERM).
bool color_wanted(ColorChoice choice, bool stdout_is_terminal, const EnvLookup& env = process_environment);

struct TerminalStyle {
  bool color = false;

  // The word in the colour of what it says, for verdicts and their kin: green for a pass
  // ("pass", "passed", "gate passed", "better"), red for a failure ("fail", "error", "flaky",
  // "FAILED", "GATE FAILED", "port!", "FLAKY", "SURVIVED": a mutant no test kills), yellow
  // for what needs a look without being a failure of the driver ("WORSE", "untested",
  // "skipped", "missing", "n/d"); anything else plain.
  std::string verdict(const std::string& word) const;
  // The same padded to `width` columns (the padding outside the colour, so that columns line
  // up whether or not there is colour).
  std::string verdict(const std::string& word, size_t width) const;
  std::string bold(const std::string& text) const;
};

// "1 function", "2 functions", "0 functions": `singular` with an "s" for any count but 1, or
// `plural` where given ("1 match", "2 matches").
std::string count_of(size_t n, const std::string& singular, const std::string& plural = {});

// `text` padded with spaces to `width` columns (longer text is left as it is). Columns are
// bytes: the names and numbers of a table are ASCII.
std::string pad_to(const std::string& text, size_t width);

}  // namespace sc
