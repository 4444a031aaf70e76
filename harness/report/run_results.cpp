// The results document, JUnit and coverage of one run (harness/report/run_results.h).
#include "harness/report/run_results.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "harness/report/gate.h"
#include "harness/core/error.h"
#include "harness/registry/placement.h"
#include "harness/report/history.h"
#include "harness/report/junit.h"
#include "harness/report/schema.h"

namespace sc {

using nlohmann::json;

json results_of_run(const RunRecord& run, const RunSelection& selection, const GitInfo& git, const Coverage* coverage) {
  json doc = results_document(run.info, run.device, run.results);
  json ids = json::array();
  for (const auto* f : selection.functions) ids.push_back(f->name());
  doc["selection"] = {{"filter", selection.filter}, {"functions", ids}, {"max_samples", selection.max_samples}};
  if (!selection.inputs.empty()) doc["selection"]["inputs"] = selection.inputs;
  doc["git"] = {{"commit", git.commit}, {"branch", git.branch}, {"dirty", git.dirty}};
  doc["repeat"] = run.repeat;
  doc["summary"]["flaky"] = run.flaky.size();
  if (run.repeat > 1)
    for (size_t i = 0; i < run.repeats.size(); ++i) {
      std::vector<json> records;
      for (const auto& r : run.repeats[i]) records.push_back(to_json(r, *run.results[i].first));
      doc["functions"][i] = merge_repeats(records);
    }
  if (coverage) doc["coverage"] = coverage->to_json();
  make_utf8(doc);
  return doc;
}

std::string junit_of_run(const RunRecord& run, const json& doc, const RunSelection& selection, const Compiler& library,
                         const GitInfo& git) {
  const LibraryIndex& index = library.library_index();
  const std::filesystem::path& library_root = library.library_root();
  const std::string key = driver_key(doc);
  const DeviceInfo& device = run.device;
  JUnitSuite suite{"shaderconf " + key, run.info.started, {}};
  suite.properties = {{"driver", key},
                      {"driver_name", device.driver_name},
                      {"driver_info", device.driver_info},
                      {"device", device.name},
                      {"commit", git.commit},
                      {"dirty", git.dirty ? "true" : "false"},
                      {"library_root", run.info.library_root},
                      {"filter", selection.filter}};
  const auto where = [&](const std::string& function, const std::string& file) -> std::pair<std::string, int> {
    int line = 0;
    for (const auto& d : index.definitions(function))
      if (d.file == file) line = d.line;
    return {repository_relative(library_root / file, file), line};
  };
  std::vector<JUnitCase> cases;
  for (size_t i = 0; i < run.results.size(); ++i) {
    const auto& [f, r] = run.results[i];
    const bool is_flaky = std::find(run.flaky.begin(), run.flaky.end(), f->name()) != run.flaky.end();
    const auto [file, line] = where(f->function, r.file);
    JUnitCase c{junit_classname(r.file), r.id, r.wall_s, is_flaky ? "flaky" : to_string(r.verdict), "", "", file, line};
    if (r.not_judged()) {
      c.outcome = "skipped";
      c.message = std::string(to_string(r.verdict)) + ": " + r.error;
    } else if (is_flaky) {
      c.message = "flaky: the verdict differs between " + std::to_string(run.repeat) + " identical runs";
      for (const auto& rep : run.repeats[i]) c.details += std::string(to_string(rep.verdict)) + "\n";
    } else if (!r.passed()) {
      c.message = r.summary();
      c.details = r.report(*f);
    }
    cases.push_back(std::move(c));
  }
  const auto& chosen = selection.functions;
  for (const auto& f : Registry::global().functions()) {
    if (std::find(chosen.begin(), chosen.end(), &f) != chosen.end()) continue;
    const std::string placed = placed_file(f, library);
    const auto [file, line] = where(f.function, placed);
    cases.push_back({junit_classname(placed), f.name(), 0, "skipped",
                     selection.only ? "not run: not selected by this run (--filter '" + selection.filter + "', --since)"
                                    : "not run: not selected by --filter '" + selection.filter + "'",
                     "", file, line});
  }
  return junit_xml(suite, cases);
}

Coverage coverage_of_run(const LibraryIndex& index, const DerivedDeclarations& from_code,
                         const std::vector<std::pair<const FunctionUnderTest*, FunctionResult>>& results) {
  std::vector<FunctionUnderTest> covering = Registry::global().functions();
  for (const auto& f : from_code.functions) {
    const auto it = std::find_if(results.begin(), results.end(), [&](const auto& p) { return p.first->name() == f.name(); });
    if (it == results.end() || it->second.verdict != Verdict::skipped) covering.push_back(f);
  }
  Coverage coverage = coverage_of(index, covering);
  for (auto& u : coverage.untested) {
    for (const auto& r : from_code.refused)
      if (r.function == u.function) u.why = r.why;
    for (const auto& [f, r] : results)
      if (f->function == u.function && r.verdict == Verdict::skipped) u.why = r.error;
  }
  return coverage;
}

namespace {

namespace fs = std::filesystem;

// Whether writing `a` could replace the file `b` (or `b` is `a`'s file): the same file now
// (hard or symbolic links), or the same path once relative parts and symbolic links of the
// directories are resolved (neither need exist yet).
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::equivalent(a, b, ec)) return true;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, ec), ec);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return ca == cb || fs::absolute(a, ec).lexically_normal() == cb;
}

}  // namespace

long long record_run(const json& doc, const fs::path& history, const std::string& branch) {
  History h(history);
  return (long long)h.record(doc, "run", run_origin(branch)).run_id;
}

std::string why_not_writable(const std::string& s) {
  if (s.empty()) return "an empty value: leave the option out for the default";
  const fs::path p = s;
  std::error_code ec;
  const fs::file_status st = fs::status(p, ec);
  if (fs::is_directory(st)) return "'" + s + "' is a directory: name a file";
  // The file is replaced whole (write_file_atomically): a device or a pipe would be replaced too.
  if (fs::exists(st) && !fs::is_regular_file(st)) return "'" + s + "' is not a regular file";
  // write_file_atomically makes the missing directories, writes <file>.tmp.PID beside the
  // file and renames it: tried here, in the file's directory where it exists, else the
  // nearest one above that must take the new directories.
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (fs::is_directory(dir, ec)) {
    const std::string probe = s + ".tmp." + std::to_string(getpid());
    const int fd = open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    const int err = errno;  // read before the message is built, which may change it
    if (fd < 0) return "cannot write '" + s + "': cannot create a file in " + dir.string() + ": " + std::strerror(err);
    close(fd);
    unlink(probe.c_str());
    return {};
  }
  fs::path above = dir;
  while (!fs::exists(above, ec) && above.has_parent_path() && above != above.parent_path()) above = above.parent_path();
  if (!fs::is_directory(above, ec)) return "cannot write '" + s + "': " + above.string() + " is not a directory";
  if (access(above.c_str(), W_OK | X_OK) != 0) {
    const int err = errno;
    return "cannot write '" + s + "': cannot make directories in " + above.string() + ": " + std::strerror(err);
  }
  return {};
}

void check_apart_from_history(const std::vector<std::pair<std::string, std::string>>& outputs, const fs::path& history) {
  if (history.empty()) return;
  for (const auto& [what, out] : outputs)
    for (const char* suffix : {"", "-wal", "-shm", "-journal"})
      if (!out.empty() && same_file(out, history.string() + suffix))
        throw Error(what + " " + out + " is the history database " + history.string() + suffix +
                    ": give another file for the results (or --history elsewhere)");
}

}  // namespace sc
