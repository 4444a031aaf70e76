// The mutation campaign of `shaderconf mutate`: the suite's power, measured by the suite itself.
// Small wrong changes of every function body of the library (mutate.h) are applied one at a
// time to a scratch copy of it (scratch.h), and each is judged by the functions under test that
// can observe it (the mutated function and every function under test whose kernel reaches it
// through calls), in one process on one device. A mutant is
//   killed      a function that passes on the library fails, errs or times out on the mutant;
//   survived    every observer still passes: the judges let a wrong change through;
//   equivalent  every observer's kernel optimises to the original's SPIR-V (provably the same
//               computation), or a reviewed decision in the equivalence file says so;
//   stillborn   it does not compile (not a change a library could ship);
//   unjudged    no function under test that reaches it passes on the unmutated library, so
//               none can tell it from the library (those functions are listed as not judging);
//   unobserved  no function under test reaches the mutated function (a coverage gap).
// The score is killed / (killed + survived), and undefined where that is 0 / 0: a row, a file
// or a library of which nothing was judged has no score, and fails a floor, rather than the
// 100 % of a judge that was never asked.
//
// run_campaign() does the whole of it and returns every mutant's outcome; the events let a
// caller print as it goes. campaign_document() and campaign_junit() render a result.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/mutate/mutate.h"

namespace sc {

struct CampaignOptions {
  std::filesystem::path library_root;             // empty: as `run` resolves it (Compiler)
  std::vector<std::filesystem::path> include_dirs;
  std::string filter = "*";                        // functions under test (Registry::match globs)
  std::string device;                              // Vulkan device: name substring or index
  size_t shard_k = 0, shard_n = 1;                 // this run takes the mutants of index k mod n
  uint64_t seed = 1;                               // of the sample `max` draws
  size_t max = 0, max_samples = 0;                 // 0: every mutant; the whole domain
  bool all_samples = false;                        // SuiteOptions::all_samples
  bool validation = true;
  // false: killed by a function under test that fails (its port's judges and the derived
  // reference). true: by the derived reference alone, the gate of a tree with no ports: the
  // mutant's GPU values against the sets derived from the unmutated code, on kDerivedSamples
  // samples of each function unless max_samples says otherwise.
  bool derived_only = false;
  std::filesystem::path equivalent;                // reviewed equivalent mutants
  // Where `equivalent` is empty and the library is this checkout's glsl/: its committed
  // decisions, golden/mutants/equivalent.json (this project's layout). Empty: none.
  std::filesystem::path checkout;
};

struct Outcome {
  std::string outcome;  // killed, survived, equivalent, stillborn, unjudged
  std::string by;       // the function under test that killed it
  std::string detail;   // how: its verdict and numbers, or the compile error's first line
  double seconds = 0;
};

struct Tally {
  size_t mutants = 0, killed = 0, survived = 0, equivalent = 0, stillborn = 0, unjudged = 0;
  void add(const std::string& outcome);
  std::optional<double> score() const;  // killed / (killed + survived); none when nothing was judged
  std::string nothing_judged() const;   // "nothing judged: 3 unjudged (...), 1 equivalent"
  std::string score_text() const;       // "66.7%", or "undefined (nothing judged: ...)"
  nlohmann::json to_json() const;
};

// A function under test that fails on the unmutated library: it judges no mutant.
struct NotJudging {
  std::string function, file, verdict, why;
};

struct CampaignResult {
  std::filesystem::path library;       // the library root mutated
  size_t library_mutants = 0;          // every mutant of the library
  size_t candidates = 0;               // those a selected function under test observes
  std::vector<Mutant> chosen;          // this shard's, after --max
  std::vector<Outcome> outcomes;       // chosen[i]'s
  std::map<std::string, size_t> unobserved;  // "file function" -> mutants no test reaches (filter "*")
  std::vector<NotJudging> not_judging;       // by name
  nlohmann::json driver = nlohmann::json::object();
  size_t crashes = 0;                  // mutants that took the worker process down (killed)
  double wall_s = 0;

  std::map<std::pair<std::string, std::string>, Tally> per_function() const;  // (file, function)
  std::map<std::string, Tally> per_file() const;
  Tally total() const;
  // Why the library as a whole has no score, where it has none.
  std::string total_why() const;
};

struct CampaignEvents {
  std::function<void(const std::string&)> note;  // a line worth a user's reading
  // Selection done: chosen of candidates, observed by `observers` functions under test.
  std::function<void(const CampaignResult&, size_t observers)> selected;
  std::function<void(size_t i, const Mutant&)> started;  // in the worker process
  std::function<void(const Mutant&, const Outcome&)> survived;  // not reviewed as equivalent
};

CampaignResult run_campaign(const CampaignOptions& options, const CampaignEvents& events = {});

// "K/N" -> (K - 1, N) for 1 <= K <= N, digits only on either side; nullopt for anything else.
std::optional<std::pair<size_t, size_t>> parse_shard(const std::string& s);

// Reviewed decisions: survivors a person showed to be equivalent, by key, with the argument.
std::map<std::string, std::string> read_equivalent(const std::filesystem::path& file);

// The results document (format shaderconf-mutation, version 2) and the JUnit XML (one case
// per mutant: a survivor fails; what judged nothing is an error).
nlohmann::json campaign_document(const CampaignResult& r, const CampaignOptions& o, const std::string& shard);
std::string campaign_junit(const CampaignResult& r);

}  // namespace sc
