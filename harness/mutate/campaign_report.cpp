// The tally of a campaign and its renderings: the results document and the JUnit XML.
#include <cstdio>

#include "harness/mutate/campaign.h"
#include "harness/report/affected.h"
#include "harness/report/junit.h"
#include "harness/report/results.h"
#include "harness/report/schema.h"

namespace sc {

using nlohmann::json;

void Tally::add(const std::string& outcome) {
  ++mutants;
  if (outcome == "killed") ++killed;
  else if (outcome == "survived") ++survived;
  else if (outcome == "equivalent") ++equivalent;
  else if (outcome == "unjudged") ++unjudged;
  else ++stillborn;
}

std::optional<double> Tally::score() const {
  if (!killed && !survived) return std::nullopt;
  return double(killed) / double(killed + survived);
}

std::string Tally::nothing_judged() const {
  std::string parts;
  auto part = [&](size_t n, const std::string& what) {
    if (n) parts += (parts.empty() ? "" : ", ") + std::to_string(n) + " " + what;
  };
  part(unjudged, "unjudged (no function under test reaching it passes on the unmutated library)");
  part(equivalent, "equivalent");
  part(stillborn, "stillborn");
  return "nothing judged: " + (parts.empty() ? std::string("no mutant ran") : parts);
}

std::string Tally::score_text() const {
  const auto s = score();
  if (!s) return "undefined (" + nothing_judged() + ")";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", 100 * *s);
  return buf;
}

json Tally::to_json() const {
  json j = {{"mutants", mutants}, {"killed", killed}, {"survived", survived}, {"equivalent", equivalent},
            {"stillborn", stillborn}, {"unjudged", unjudged}, {"score", nullptr}};
  if (const auto s = score()) j["score"] = *s;
  else j["nothing_judged"] = nothing_judged();
  return j;
}

std::map<std::pair<std::string, std::string>, Tally> CampaignResult::per_function() const {
  std::map<std::pair<std::string, std::string>, Tally> out;
  for (size_t i = 0; i < chosen.size(); ++i) out[{chosen[i].file, chosen[i].function}].add(outcomes[i].outcome);
  return out;
}

std::map<std::string, Tally> CampaignResult::per_file() const {
  std::map<std::string, Tally> out;
  for (size_t i = 0; i < chosen.size(); ++i) out[chosen[i].file].add(outcomes[i].outcome);
  return out;
}

Tally CampaignResult::total() const {
  Tally t;
  for (const auto& o : outcomes) t.add(o.outcome);
  return t;
}

std::string CampaignResult::total_why() const {
  return !chosen.empty()         ? total().nothing_judged()
         : library_mutants == 0  ? "nothing judged: the library has no function body to mutate"
         : candidates == 0       ? "nothing judged: no selected function under test reaches a mutant of the library"
                                 : "nothing judged: no mutant chosen";
}

json campaign_document(const CampaignResult& r, const CampaignOptions& o, const std::string& shard) {
  json mutants = json::array(), functions = json::array(), file_scores = json::object();
  for (size_t i = 0; i < r.chosen.size(); ++i) {
    const Mutant& m = r.chosen[i];
    const Outcome& out = r.outcomes[i];
    mutants.push_back({{"key", m.key}, {"file", m.file}, {"line", m.line}, {"function", m.function}, {"op", m.op},
                       {"before", m.before}, {"after", m.after}, {"outcome", out.outcome}, {"by", out.by},
                       {"detail", out.detail}, {"seconds", out.seconds}});
  }
  for (const auto& [key, t] : r.per_function()) {
    json j = t.to_json();
    j["file"] = key.first;
    j["function"] = key.second;
    functions.push_back(j);
  }
  for (const auto& [file, t] : r.per_file()) file_scores[file] = t.to_json();
  const Tally total = r.total();
  json summary = total.to_json();
  if (!total.score()) summary["nothing_judged"] = r.total_why();
  json un = json::object();
  for (const auto& [fn, n] : r.unobserved) un[fn] = n;
  json not_judging = json::array();
  for (const auto& b : r.not_judging)
    not_judging.push_back({{"function", b.function}, {"file", b.file}, {"verdict", b.verdict}, {"why", b.why}});
  const GitInfo git = git_info(r.library);
  // Version 2: a score is null where nothing was judged (with "nothing_judged", why), the
  // outcome "unjudged", and not_judging's entries are objects with the verdict and why.
  json doc = {{"format", "shaderconf-mutation"},
              {"version", 2},
              {"created", iso_time_now()},
              {"library_root", r.library.string()},
              {"driver", r.driver},
              {"git", {{"commit", git.commit}, {"branch", git.branch}, {"dirty", git.dirty}}},
              {"selection",
               {{"filter", o.filter}, {"seed", o.seed}, {"max", o.max}, {"shard", shard.empty() ? "1/1" : shard},
                {"max_samples", o.max_samples}, {"all_samples", o.all_samples}, {"reference", o.derived_only ? "derived" : "port"},
                {"candidates", r.candidates}}},
              {"summary", summary},
              {"wall_s", r.wall_s},
              {"functions", functions},
              {"files", file_scores},
              {"unobserved", un},
              {"not_judging", not_judging},
              {"mutants", mutants}};
  make_utf8(doc);  // paths, the branch and compile errors are the user's bytes (schema.h, utf8_text)
  return doc;
}

std::string campaign_junit(const CampaignResult& r) {
  std::vector<JUnitCase> cases;
  for (size_t i = 0; i < r.chosen.size(); ++i) {
    const Outcome& o = r.outcomes[i];
    const Mutant& m = r.chosen[i];
    const std::string outcome = o.outcome == "killed" ? "pass" : o.outcome == "survived" ? "fail" : "skipped";
    cases.push_back({junit_classname(m.file), m.key, o.seconds, outcome,
                     o.outcome + ": " + m.describe() + (o.detail.empty() ? "" : " (" + o.detail + ")"),
                     o.outcome == "survived" ? "the judges let this wrong change through: " + o.detail : "", m.file,
                     m.line});
  }
  // What judged nothing is an error of the run, not a pass: each function under test that
  // fails on the unmutated library, and a library of which no mutant was judged.
  for (const auto& b : r.not_judging)
    cases.push_back({junit_classname(b.file), b.function, 0, "not-judged",
                     b.function + " does not pass on the unmutated library (" + b.verdict + "): it judges no mutant",
                     b.why, b.file, 0});
  if (!r.total().score())
    cases.push_back({"shaderconf.mutate", "mutation score", 0, "not-judged",
                     "the mutation score is undefined: " + r.total_why(), r.total_why(), "", 0});
  return junit_xml("shaderconf mutate", cases, iso_time_now());
}

}  // namespace sc
