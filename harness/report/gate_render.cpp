// The gate's rendering: the report that gate() computed (gate.cpp) as the terminal's table,
// JUnit XML and the pull-request comment's Markdown. Nothing here reads a document.
#include <algorithm>
#include <bit>
#include <cctype>
#include <cstdio>
#include <sstream>
#include <string_view>

#include "harness/report/anchor.h"
#include "harness/report/gate.h"
#include "harness/report/junit.h"
#include "harness/report/schema.h"

namespace sc {

namespace {

std::string num(uint64_t x) { return std::to_string(x); }
std::string pad(const std::string& s, size_t w) { return s.size() >= w ? s : s + std::string(w - s.size(), ' '); }

// A path or file name as Markdown code when it is made of ordinary path characters; anything
// else (a backtick would end the code span, and backslash escapes do not work inside one) as
// escaped text.
std::string md_code(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum((unsigned char)c) || c == '_' || c == '.' || c == '/' || c == '-' || c == '+';
  });
  return plain ? "`" + s + "`" : md_escape(s);
}

// A link target in Markdown: characters that would end it or break it percent-encoded.
std::string md_url(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (c <= 0x20 || c == '(' || c == ')' || c == '<' || c == '>' || c == '"' || c == '`' || c == '\\' || c >= 0x7f) {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    } else {
      out += char(c);
    }
  }
  return out;
}

std::string opt_num(const std::optional<uint64_t>& x) { return x ? num(*x) : "-"; }

// Where a function is defined, for a message: "glsl/common/brdf.glsl:40".
std::string where(const GateFunction& g) {
  const std::string& file = g.path.empty() ? g.file : g.path;
  return file.empty() ? std::string("an unknown place") : file + (g.line > 0 ? ":" + std::to_string(g.line) : "");
}

// Text as one Markdown code span where it can be one (no backtick, no line break: nothing in
// it is then read as Markdown), else escaped text.
std::string md_span(const std::string& s) {
  const std::string t = utf8_text(s);
  if (t.empty() || t.find_first_of("`\n\r") != std::string::npos) return md_escape(t);
  return "`" + t + "`";
}

// The call of one recorded value, every input in hex and decimal, in the signature's order:
// "D_GGX(NdotH=0x39a3ebf2 (0.000312655757), roughness=0x33800000 (5.96046448e-08))".
std::string call_of(const std::string& id, const GateSample& w) {
  std::string in;
  for (size_t i = 0; i < w.inputs.size(); ++i)
    in += (i ? ", " : "") + w.inputs[i].first + "=" + hex_and_decimal(w.inputs[i].second);
  return id + "(" + in + ")" + (w.component ? "[" + num(w.component) + "]" : "");
}

// What the value broke, by the list it comes from (worst_samples): which rule and whose set.
std::string rule_of(const GateSample& w) {
  if (w.source == "port")
    return "the port's exact value (\"GPU\" here) lies outside the set derived from the code's SPIR-V: the code and "
           "its port compute different maths";
  if (w.source == "derived")
    return "the GPU value lies outside the set derived from the code's own SPIR-V under precision.md: the driver is "
           "outside the rules for this code";
  if (w.source == "worst") return "the GPU value lies outside the allowed set of the port's reference under precision.md";
  if (w.source == "strict")
    return "strict judge: the value of the formula as written (lavapipe, SignedZeroInfNanPreserve) differs from the "
           "float port's";
  if (w.source == "against") return "the GPU value lies outside the set derived from the old code";
  return "no value left its allowed set; this is the value farthest from the reference, what the max and p99.9 ULP "
         "rules measure";
}

// A word for a POSIX shell: as it is where it holds only characters no shell treats
// specially, else in single quotes (a quote inside as '\'').
std::string shell_word(const std::string& w) {
  const bool plain = !w.empty() && std::all_of(w.begin(), w.end(), [](char c) {
    return std::isalnum((unsigned char)c) || std::string_view("_./=,:+-@%").find(c) != std::string_view::npos;
  });
  if (plain) return w;
  std::string out = "'";
  for (char c : w) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::string hex_and_decimal(const std::string& bits) {
  const bool hex = bits.size() > 2 && bits.size() <= 10 && bits[0] == '0' && bits[1] == 'x' &&
                   std::all_of(bits.begin() + 2, bits.end(), [](char c) { return std::isxdigit((unsigned char)c); });
  if (!hex) return bits;
  const float f = std::bit_cast<float>(uint32_t(std::stoul(bits.substr(2), nullptr, 16)));
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.9g", double(f));
  return bits + " (" + buf + ")";
}

std::string reproduce_command(const std::string& library_root, const std::string& driver_key, const std::string& device,
                              const std::string& id, const std::vector<std::pair<std::string, std::string>>& inputs) {
  std::string cmd = "shaderconf run";
  if (!library_root.empty()) {
    // The library at the top of its repository is "." (repository_relative looks for the
    // repository above the path, and would name the directory itself).
    std::error_code ec;
    const std::string root = std::filesystem::exists(std::filesystem::path(library_root) / ".git", ec)
                                 ? "."
                                 : repository_relative(library_root, std::filesystem::path(library_root).filename().string());
    cmd += " --library-root " + shell_word(root.empty() ? "." : root);
  }
  // lavapipe is the default device; another driver's value is reproduced on that driver.
  if (driver_key != "MESA_LLVMPIPE" && !device.empty()) cmd += " --device " + shell_word(device);
  cmd += " --filter " + shell_word(id);
  if (!inputs.empty()) {
    std::string in;
    for (size_t i = 0; i < inputs.size(); ++i) in += (i ? "," : "") + inputs[i].first + "=" + inputs[i].second;
    cmd += " --inputs " + shell_word(in);
  }
  return cmd;
}

std::string md_escape(const std::string& s) {
  std::string out;
  // Bytes that are not UTF-8 (a path's) as text (schema.h, utf8_text): a comment is UTF-8.
  for (char c : utf8_text(s)) {
    if (c == '\n' || c == '\r') {
      out += ' ';
      continue;
    }
    if (c == '|' || c == '*' || c == '_' || c == '`' || c == '[' || c == ']' || c == '<' || c == '>' || c == '\\')
      out += '\\';
    out += c;
  }
  return out;
}

std::string GateReport::table(const TerminalStyle& style) const {
  std::ostringstream s;
  s << "gate: " << driver << " (" << driver_key << ") against " << (baseline_path.empty() ? "the baseline" : baseline_path)
    << "\n      slack on max and p99.9: " << slack.describe() << "\n";
  for (const auto& n : notes) s << "note: " << n << "\n";
  for (const auto& f : failures) s << style.verdict("FAILED") << ": " << f << "\n";
  if (nothing_affected()) s << "nothing affected since " << since << ": no function under test to judge\n";
  // An untested function has no baseline and no value now: its row says "no test".
  const auto before_of = [](const GateChange& c) { return c.what == "untested" ? std::string() : c.before; };
  const auto after_of = [](const GateChange& c) { return c.what == "untested" ? std::string("no test") : c.after; };
  // Every column as wide as its longest cell, the header's included: a long function name
  // (get_shading_normal_bc5_texture, a renderer's longer ones) would push the rest out of line.
  size_t wid = 8, wfile = 4, wwhat = 4, wb = 8, wa = 3;
  for (const auto& c : changes) {
    wid = std::max(wid, c.id.size());
    wfile = std::max(wfile, c.file.size());
    wwhat = std::max(wwhat, c.what.size());
    wb = std::max(wb, before_of(c).size());
    wa = std::max(wa, after_of(c).size());
  }
  // A verdict cell in its colour (the word alone; the padding outside the colour).
  const auto cell = [&](const GateChange& c, const std::string& text, size_t w) {
    return c.what == "verdict" || c.what == "flaky" || c.what == "untested" || c.what == "function" ? style.verdict(text, w)
                                                                                                    : pad(text, w);
  };
  const std::vector<std::string> better_ids = better_functions();
  const size_t worse_count = worse_functions().size();
  for (const bool want_worse : {true, false}) {
    const size_t rules = want_worse ? worse() : better();
    if (rules == 0) continue;
    // Counted in functions, the rules they broke beside: "WORSE (3)" for one function that
    // broke three read as three functions.
    s << "\n"
      << (want_worse ? style.verdict("WORSE") + ": " + count_of(worse_count, "function") + ", " +
                           count_of(rules, "rule broken", "rules broken")
                     : style.verdict("better") + ": " + count_of(better_ids.size(), "function") + ", " +
                           count_of(rules, "change"))
      << "\n  " << pad("function", wid) << "  " << pad("file", wfile) << "  " << pad("what", wwhat) << "  "
      << pad("baseline", wb) << "  " << pad("now", wa) << "  change\n";
    for (const auto& c : changes)
      if (c.worse == want_worse)
        s << "  " << pad(c.id, wid) << "  " << pad(c.file, wfile) << "  " << pad(c.what, wwhat) << "  "
          << cell(c, before_of(c), wb) << "  " << cell(c, after_of(c), wa) << "  " << c.note << "\n";
  }
  if (!added.empty()) {
    s << "\nnew, not in the baseline (`shaderconf baseline update` adds them):";
    for (const auto& id : added) s << " " << id;
    s << "\n";
  }
  if (!not_run.empty()) {
    s << "\nnot run (" << (since.empty() ? "outside this run's selection" : "not affected by the changes since " + since) << "):";
    for (const auto& id : not_run) s << " " << id;
    s << "\n";
  }
  s << "\n" << count_of(compared.size(), "function") << " compared: " << worse_count << " worse, " << better_ids.size()
    << " better: " << style.verdict(failed() ? "GATE FAILED" : "gate passed") << "\n";
  return s.str();
}

std::string GateReport::junit(const std::string& timestamp) const {
  JUnitSuite suite{"shaderconf gate " + driver_key, timestamp,
                   {{"driver", driver_key}, {"driver_name", driver}, {"commit", commit}, {"dirty", dirty ? "true" : "false"},
                    {"baseline", baseline_display.empty() ? baseline_path : baseline_display}}};
  std::vector<JUnitCase> cases;
  for (const auto& [id, g] : functions) {
    JUnitCase c{junit_classname(g.file), id, g.wall_s, "pass", "", "", g.path.empty() ? g.file : g.path, g.line};
    std::string what;
    bool against_baseline = false;
    for (const auto& ch : changes)
      if (ch.worse && ch.id == id) {
        const bool untested = ch.what == "untested";
        against_baseline = against_baseline || !untested;
        what += what.empty() ? "" : "; ";
        // A function without a test has no "before" and "after", only where it is and why
        // nothing judges it.
        if (untested && !g.function.empty())
          what += "no test: " + id + " is defined at " + where(g) + "; " + untested_advice(ch.why);
        else if (untested)
          what += ch.note;
        else
          what += ch.what + " " + ch.before + " -> " + ch.after;
        c.details += untested ? "no test: " + (g.function.empty() ? ch.note : id + " is defined at " + where(g) + "; " +
                                                                            untested_advice(ch.why)) + "\n"
                              : ch.what + ": " + ch.before + " -> " + ch.after + (ch.note.empty() ? "" : " (" + ch.note + ")") + "\n";
      }
    if (!what.empty()) {
      c.outcome = "fail";
      c.message = (against_baseline ? "worse than the baseline: " : "") + what;
      if (g.worst) {
        // As the comment gives it: inputs in the signature's order, hex and decimal.
        const GateSample& w = *g.worst;
        c.details += "worst input: " + call_of(id, w) + ": GPU " + hex_and_decimal(w.gpu) +
                     (w.allowed_lo.empty() && w.allowed_hi.empty()
                          ? ""
                          : ", allowed [" + hex_and_decimal(w.allowed_lo) + ", " + hex_and_decimal(w.allowed_hi) + "]") +
                     ", reference " + w.reference + ", " + num(w.ulps_from_reference) + " ULP from the reference\n" +
                     "rule broken there: " + rule_of(w) + "\n" +
                     "reproduce: " + reproduce_command(library_root, driver_key, device, id, w.inputs) + "\n";
      }
    } else if (std::find(not_run.begin(), not_run.end(), id) != not_run.end()) {
      c.outcome = "skipped";
      c.message = since.empty() ? "not run: outside this run's selection (in the baseline)"
                                : "not run: not affected by the changes since " + since + " (in the baseline)";
    }
    cases.push_back(std::move(c));
  }
  for (const auto& f : failures) cases.push_back({"gate", "gate", 0, "error", f, f, "", 0});
  return junit_xml(suite, cases);
}

namespace {

// The pieces of the pull-request comment (GateReport::markdown), in the order it has them.
struct Comment {
  const GateReport& rep;
  const std::string& dashboard_url;
  const CodeHost& host;
  std::ostringstream& s;

  std::string link(const std::string& id, const std::string& text) const {
    return dashboard_url.empty() ? text : "[" + text + "](" + md_url(dashboard_url) + "#" + dashboard_anchor(id) + ")";
  }
  // A file and line as a reader of the repository names it, linked at the change's head
  // commit where the CI's environment says where that is.
  std::string file_link(const GateFunction& g) const {
    const std::string& file = g.path.empty() ? g.file : g.path;
    const std::string text = file + (g.line > 0 ? ":" + std::to_string(g.line) : "");
    const std::string url = host.file_url(file, g.line);
    return url.empty() ? md_span(text) : "[" + md_span(text) + "](" + md_url(url) + ")";
  }

  // The first line: what a reviewer needs from the notification alone.
  void heading(const std::vector<std::string>& worse_ids) const {
    s << "### shaderconf gate ";
    if (!rep.failed() && rep.nothing_affected()) {
      // The same comment replaces a failing one of an earlier push: it must say why it passes.
      s << "passed: nothing affected since " << md_escape(rep.since) << "\n\n"
        << "No function under test is affected by the changes since " << md_escape(rep.since)
        << ": none was run, and the baseline's are unchanged.\n\n";
    } else if (!rep.failed()) {
      s << "passed: " << count_of(rep.compared.size(), "function") << " compared, none worse\n\n";
    } else if (!worse_ids.empty()) {
      s << "failed: " << count_of(worse_ids.size(), "function") << " got worse (";
      for (size_t i = 0; i < worse_ids.size() && i < 5; ++i) s << (i ? ", " : "") << md_escape(worse_ids[i]);
      s << (worse_ids.size() > 5 ? ", ...)" : ")") << "\n\n";
    } else {
      s << "failed: " << md_escape(rep.failures.front()) << "\n\n";
    }
  }

  // A short commit, as code hosts abbreviate it; linked where the CI says where. Under a pull
  // request the job checks out the merge of the branch into its base, whose lines need not be
  // the branch's: the links go to the head the reviewer reads, and the line says both.
  void commit_line() const {
    s << "- commit: ";
    if (host.linked()) {
      s << "[" << md_code(host.head_sha.substr(0, 12)) << "](" << md_url(host.commit_url()) << ")";
      if (!rep.commit.empty() && rep.commit != host.head_sha)
        s << " (the change's head; the job judged its checkout " << md_code(rep.commit.substr(0, 12))
          << ", the merge of the change into its target)";
    } else {
      s << (rep.commit.empty() ? std::string("not recorded") : md_code(rep.commit.substr(0, 12)));
    }
    s << (rep.dirty ? " with uncommitted changes (a dirty tree)" : "") << "\n";
  }

  void facts(size_t worse_count) const {
    s << "- driver: " << md_escape(rep.driver) << " (" << md_code(rep.driver_key) << ")\n";
    commit_line();
    if (!host.linked() && !host.note.empty()) s << "- links: none (" << md_escape(host.note) << ")\n";
    s << "- baseline: " << (rep.baseline_display.empty() ? std::string("given in memory") : md_code(rep.baseline_display))
      << "; slack on max and p99.9: " << md_escape(rep.slack.describe()) << "\n";
    // In functions, as the heading counts them.
    s << "- " << count_of(rep.compared.size(), "function") << " compared: " << worse_count << " worse, "
      << rep.better_functions().size() << " better\n";
    // The default is no URL: a relative link in a pull-request comment resolves against the
    // code host's page, never the CI artifact, so it would be broken.
    if (dashboard_url.empty())
      s << "- dashboard: not linked; give `shaderconf gate --dashboard-url URL` where CI publishes it\n";
    s << "\n";
    for (const auto& n : rep.notes) s << "> " << md_escape(n) << "\n\n";
    for (const auto& f : rep.failures) s << "> **failed:** " << md_escape(f) << "\n\n";
  }

  // Both sides of a function that got worse, changed cells in bold.
  void change_table(const GateFunction& g) const {
    const auto row = [&](const char* label, const std::string& before, const std::string& after) {
      s << "| " << label << " | " << md_escape(before) << " | "
        << (before != after ? "**" + md_escape(after) + "**" : md_escape(after)) << " |\n";
    };
    s << "| | baseline | now |\n|---|---|---|\n";
    row("verdict", g.verdict_before, g.verdict_after);
    row("max ULP", opt_num(g.max_before), opt_num(g.max_after));
    row("p99.9 ULP", opt_num(g.p999_before), opt_num(g.p999_after));
    row("failed values", opt_num(g.failed_before), opt_num(g.failed_after));
    s << "\n";
  }

  // Every rule a function broke; one without a test says where it is, why nothing judges it
  // and what would, never "- -> untested".
  void rules(const std::string& id, const GateFunction* g) const {
    for (const auto& c : rep.changes)
      if (c.worse && c.id == id && c.what == "untested")
        s << "- **no test**: " << (g && !g->function.empty() ? md_escape(id) + " is defined at " +
                                                                 (g->path.empty() && g->file.empty() ? "an unknown place" : file_link(*g)) +
                                                                 ", new since the baseline; " + md_escape(untested_advice(c.why))
                                                           : md_escape(c.note))
          << "\n";
      else if (c.worse && c.id == id)
        s << "- **" << md_escape(c.what) << "** " << md_escape(c.before) << " -> " << md_escape(c.after)
          << (c.note.empty() ? "" : ": " + md_escape(c.note)) << "\n";
  }

  void worst_input(const std::string& id, const GateSample& w) const {
    s << "\n"
      << (w.source == "port"      ? "Worst input where the code and its port differ (\"GPU\" is the port's value):"
          : w.source == "derived" ? "Worst input outside the sets derived from the code:"
          : w.source == "worst"   ? "Worst input (outside the allowed set):"
          : w.source == "strict"  ? "Worst input of the strict judge (differs from the formula as written):"
                                  : "Largest error (no value failed):")
      << "\n\n"
      << "- input: " << md_span(call_of(id, w)) << "\n"
      << "- GPU: " << md_span(hex_and_decimal(w.gpu));
    if (!w.allowed_lo.empty() || !w.allowed_hi.empty())
      s << ", allowed set [" << md_span(hex_and_decimal(w.allowed_lo)) << ", " << md_span(hex_and_decimal(w.allowed_hi))
        << "]";
    s << "; reference " << md_escape(w.reference) << ", " << w.ulps_from_reference << " ULP from the reference\n"
      << "- rule broken: " << md_escape(rule_of(w)) << "\n"
      << "- reproduce this input: " << md_span(reproduce_command(rep.library_root, rep.driver_key, rep.device, id, w.inputs))
      << "\n"
      << "- the whole function: " << md_span(reproduce_command(rep.library_root, rep.driver_key, rep.device, id, {})) << "\n";
  }

  void worse_function(const std::string& id) const {
    const auto it = rep.functions.find(id);
    const GateFunction* g = it == rep.functions.end() ? nullptr : &it->second;
    s << "#### " << md_escape(id);
    if (g && !(g->path.empty() && g->file.empty())) s << " in " << file_link(*g);
    if (!dashboard_url.empty()) s << ": " << link(id, "dashboard panel");
    s << "\n\n";
    // A function without a test has no records to compare, only where it is defined.
    const bool under_test = std::any_of(rep.changes.begin(), rep.changes.end(), [&](const GateChange& c) {
      return c.worse && c.id == id && c.what != "untested";
    });
    if (g && under_test) change_table(*g);
    rules(id, g);
    if (g && g->worst) worst_input(id, *g->worst);
    s << "\n";
  }

  // The differential judge, function by function: a refactor or a change of the maths.
  void against() const {
    if (rep.against.empty()) return;
    s << "#### Against the code at " << md_escape(rep.since.empty() ? std::string("the old revision") : rep.since) << "\n\n";
    for (const auto& a : rep.against) {
      s << "- " << md_code(a.id) << ": ";
      if (a.verdict == Verdict::pass) {
        s << "within the rules of the old code (a refactor some conformant driver could have produced from it)\n";
      } else if (a.verdict == Verdict::fail) {
        s << "**changes the maths**: " << a.failed << " of " << a.values << " values outside the old code's sets";
        if (a.worst) {
          const GateSample& w = *a.worst;
          s << "; worst input " << md_span(call_of(a.id, w)) << ": GPU " << md_span(hex_and_decimal(w.gpu))
            << ", old code's set [" << md_span(hex_and_decimal(w.allowed_lo)) << ", " << md_span(hex_and_decimal(w.allowed_hi))
            << "]";
          // Streamed piece by piece: GCC 12's -Wrestrict misfires on "[" + a string here.
          if (a.current_lo == "any")
            s << ", current code's anything";
          else if (!a.current_lo.empty())
            s << ", current code's [" << md_code(a.current_lo) << ", " << md_code(a.current_hi) << "]";
        }
        s << "\n";
      } else {
        s << "not compared: " << md_escape(a.note) << "\n";
      }
    }
    s << "\n";
  }

  // The rest is folded: a reviewer opens it when needed. <summary> is HTML, where Markdown
  // escapes do not apply, so it carries only counts and fixed words.
  void folded() const {
    if (rep.better() > 0) {
      s << "<details><summary>" << count_of(rep.better(), "change") << " better (update the baseline to keep them)</summary>\n\n"
        << "| function | file | what | baseline | now | change |\n|---|---|---|---|---|---|\n";
      for (const auto& c : rep.changes)
        if (!c.worse)
          s << "| " << link(c.id, md_escape(c.id)) << " | " << (c.file.empty() ? "" : md_code(c.file)) << " | "
            << md_escape(c.what) << " | " << md_escape(c.before) << " | " << md_escape(c.after) << " | " << md_escape(c.note)
            << " |\n";
      s << "\n</details>\n\n";
    }
    if (!rep.added.empty()) {
      s << "<details><summary>" << count_of(rep.added.size(), "new function") << ", not in the baseline "
        << "(<code>shaderconf baseline update</code> adds them)</summary>\n\n";
      for (const auto& id : rep.added) s << "- " << link(id, md_escape(id)) << "\n";
      s << "\n</details>\n\n";
    }
    if (!rep.not_run.empty()) {
      s << "<details><summary>" << count_of(rep.not_run.size(), "function") << " not run ("
        << (rep.since.empty() ? "outside this run's selection" : "not affected by the changes since the revision gated")
        << ")</summary>\n\n";
      for (const auto& id : rep.not_run) s << "- " << md_escape(id) << "\n";
      s << "\n</details>\n";
    }
  }
};

}  // namespace

std::string GateReport::markdown(const std::string& dashboard_url, const CodeHost& host) const {
  std::ostringstream s;
  const Comment comment{*this, dashboard_url, host, s};
  const std::vector<std::string> worse_ids = worse_functions();
  comment.heading(worse_ids);
  comment.facts(worse_ids.size());
  for (const auto& id : worse_ids) comment.worse_function(id);
  comment.against();
  comment.folded();
  return s.str();
}

}  // namespace sc
