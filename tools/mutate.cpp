// shaderconf mutate: the suite's power, measured by the suite itself (harness/mutate/
// campaign.h says what a mutant's outcomes are and how the score is counted). This file parses
// the options and prints; the campaign runs in harness/mutate.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "harness/core/error.h"
#include "harness/mutate/campaign.h"
#include "harness/report/results.h"
#include "tools/commands.h"

namespace sc::tool {

namespace fs = std::filesystem;

namespace {

struct MutateOptions {
  CampaignOptions campaign;
  std::string library_root, shard, output, junit, equivalent, reference = "port";
  std::vector<std::string> include_dirs;
  double min_score = -1;
};

void print_tables(const CampaignResult& r) {
  std::printf("\n%-22s %-26s %7s %6s %8s %10s %9s %8s %7s\n", "file", "function", "mutants", "killed", "survived",
              "equivalent", "stillborn", "unjudged", "score");
  for (const auto& [key, t] : r.per_function())
    std::printf("%-22s %-26s %7zu %6zu %8zu %10zu %9zu %8zu %7s\n", key.first.c_str(), key.second.c_str(), t.mutants,
                t.killed, t.survived, t.equivalent, t.stillborn, t.unjudged, t.score() ? t.score_text().c_str() : "-");
  std::printf("\nper file:\n");
  for (const auto& [file, t] : r.per_file())
    std::printf("  %-22s %5zu killed of %5zu judged: %s\n", file.c_str(), t.killed, t.killed + t.survived,
                t.score_text().c_str());
  if (!r.unobserved.empty()) {
    std::printf("\nnot observed by any function under test (no mutant run):\n");
    for (const auto& [fn, n] : r.unobserved) std::printf("  %s (%zu mutants)\n", fn.c_str(), n);
  }
}

int run_mutate(MutateOptions& mo) {
  // The options' values were checked as they were parsed; the filter's patterns are checked
  // here, before any work.
  CampaignOptions& o = mo.campaign;
  check_filter(o.filter, Compiler(mo.library_root, "off", as_paths(mo.include_dirs)));
  if (!mo.shard.empty()) std::tie(o.shard_k, o.shard_n) = *parse_shard(mo.shard);
  o.library_root = mo.library_root;
  o.include_dirs = as_paths(mo.include_dirs);
  o.derived_only = mo.reference == "derived";
  o.equivalent = mo.equivalent;
  o.checkout = checkout_dir();
  const bool tty = isatty(fileno(stderr));
  CampaignEvents events;
  size_t chosen = 0;
  events.note = [](const std::string& line) { std::printf("note: %s\n", line.c_str()); };
  events.selected = [&](const CampaignResult& r, size_t observers) {
    chosen = r.chosen.size();
    std::printf("shaderconf mutate: %zu of %zu mutants (%zu functions under test observe them), library %s\n",
                r.chosen.size(), r.candidates, observers, r.library.c_str());
    std::fflush(stdout);
  };
  events.started = [&](size_t i, const Mutant& m) {
    if (tty) std::fprintf(stderr, "[%zu/%zu] %s\033[K\r", i + 1, chosen, m.describe().c_str());
  };
  events.survived = [](const Mutant& m, const Outcome& out) {
    std::printf("SURVIVED %s (%s)\n", m.describe().c_str(), out.detail.c_str());
    std::fflush(stdout);
  };
  const CampaignResult r = run_campaign(o, events);
  if (tty) std::fprintf(stderr, "\033[K");
  for (const auto& b : r.not_judging)
    std::printf("note: %s does not pass on the unmutated library (%s: %s): it judges no mutant\n", b.function.c_str(),
                b.verdict.c_str(), b.why.c_str());
  if (r.crashes) std::printf("note: %zu mutants crashed the worker process (counted as killed)\n", r.crashes);
  print_tables(r);
  const Tally total = r.total();
  const std::string score = total.score() ? total.score_text() : "undefined (" + r.total_why() + ")";
  const std::string judged = total.score() ? std::to_string(total.killed) + " killed of " +
                                                 std::to_string(total.killed + total.survived) +
                                                 " non-equivalent mutants (" + score + ")"
                                           : score;
  std::printf("\nmutation score: %s; %zu equivalent, %zu stillborn, %zu unjudged; %.1f s, %.2f mutants/s\n",
              judged.c_str(), total.equivalent, total.stillborn, total.unjudged, r.wall_s,
              r.wall_s > 0 ? double(r.chosen.size()) / r.wall_s : 0.0);
  if (!mo.output.empty()) {
    write_file_atomically(mo.output, campaign_document(r, o, mo.shard).dump(2) + "\n");
    std::printf("results: %s\n", mo.output.c_str());
  }
  if (!mo.junit.empty()) {
    write_file_atomically(mo.junit, campaign_junit(r));
    std::printf("junit: %s\n", mo.junit.c_str());
  }
  if (mo.min_score < 0) return 0;
  // A floor is met only by what was judged: a function under test that judged nothing fails it
  // (its mutants' score would otherwise stand on the other functions alone), and so does a
  // library of which nothing was judged (0 of 0 is no score).
  int rc = 0;
  if (!r.not_judging.empty()) {
    std::string names;
    for (const auto& b : r.not_judging) names += (names.empty() ? "" : ", ") + b.function + " (" + b.verdict + ")";
    std::printf("the floor of %.1f%% is not met: functions under test that do not pass on the unmutated library judge no "
                "mutant: %s\n", mo.min_score, names.c_str());
    rc = 1;
  }
  if (!total.score()) {
    std::printf("the floor of %.1f%% is not met: the mutation score is undefined (%s)\n", mo.min_score,
                r.total_why().c_str());
    rc = 1;
  } else if (*total.score() * 100 < mo.min_score) {
    std::printf("mutation score %.1f%% is below the floor of %.1f%%\n", 100 * *total.score(), mo.min_score);
    rc = 1;
  }
  return rc;
}

}  // namespace

Command add_mutate_command(CLI::App& app) {
  auto o = std::make_shared<MutateOptions>();
  auto* cmd = app.add_subcommand("mutate", "small wrong changes of every function body, each judged by the suite: its mutation score");
  cmd->add_option("--library-root", o->library_root, "the library to mutate (default: as `run`)")->check(non_empty());
  add_color_option(cmd);
  add_include_dir_option(cmd, o->include_dirs);
  cmd->add_option("--filter", o->campaign.filter, "only the mutants these functions under test observe (globs, as `run`)")
      ->check(non_empty());
  cmd->add_option("--seed", o->campaign.seed, "seed of the sample that --max draws (default 1)");
  cmd->add_option("--max", o->campaign.max, "at most N mutants, drawn at random with the seed (default: all)")
      ->check(positive_count(uint64_t(std::numeric_limits<int64_t>::max())));
  cmd->add_option("--shard", o->shard, "K/N: the K-th of N interleaved parts of the mutants (a CI matrix)")
      ->check(CLI::Validator(
          [](std::string& s) {
            return parse_shard(s) ? std::string() : "'" + s + "' is not K/N with whole numbers 1 <= K <= N";
          },
          "K/N", "SHARD"));
  cmd->add_option("--max-samples", o->campaign.max_samples, "judge N samples of each domain, spread evenly over it")
      ->check(positive_count(uint64_t(std::numeric_limits<int64_t>::max())));
  cmd->add_flag("--all-samples", o->campaign.all_samples,
                "judge every point each domain declares, not the sample rule's thinned grid (docs/judging.md)");
  cmd->add_option("--output,-o", o->output, "results file (JSON, format shaderconf-mutation)")->check(writable_output());
  cmd->add_option("--junit", o->junit, "JUnit XML: one testcase per mutant (a survivor fails)")->check(writable_output());
  cmd->add_option("--equivalent", o->equivalent,
                  "reviewed equivalent mutants (default: golden/mutants/equivalent.json for this checkout's glsl/)")
      ->check(non_empty());
  cmd->add_option("--min-score", o->min_score,
                  "exit 1 when the score (percent) is below this floor, or undefined (nothing judged)")
      ->check(CLI::Validator(
          [](std::string& s) {
            // Plain decimals only: CLI::Range lets "nan" through (no comparison with it fails).
            const std::string why = "'" + s + "' is not a percentage from 0 to 100";
            if (s.empty() || s.find_first_not_of("0123456789.eE+-") != std::string::npos) return why;
            char* end = nullptr;
            const double v = std::strtod(s.c_str(), &end);
            return *end || !std::isfinite(v) || v < 0 || v > 100 ? why : std::string();
          },
          "PERCENT", "PERCENT"));
  cmd->add_option("--device", o->campaign.device, "Vulkan device: name substring or index (as `run`)")->check(non_empty());
  cmd->add_option("--reference", o->reference,
                  "what kills a mutant: 'port' (the ports' judges and the derived reference, default) or 'derived' "
                  "(the sets derived from the unmutated code alone: the power of a tree with no ports)")
      ->check(CLI::IsMember({"port", "derived"}));
  cmd->add_flag("--no-validation", [o](int64_t) { o->campaign.validation = false; }, "do not load the validation layer");
  return {cmd, [o]() -> int { return run_mutate(*o); }};
}

}  // namespace sc::tool
