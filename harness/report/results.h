// The results file: versioned JSON, one record per function tested. The gate and the
// dashboards read it, so its keys only ever grow; `version` changes when one changes meaning.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/registry/result.h"

namespace sc {

// 2: the inputs of a recorded value (worst[].inputs, ...) are a list of {name, bits, value} in
// the signature's order, where version 1 had an object keyed by name, which came back sorted.
// Readers take both (harness/report/schema.h).
inline constexpr int kResultsVersion = 2;

struct RunInfo {
  std::string library_root;
  std::string started;  // ISO 8601 UTC
  double wall_s = 0;
  double startup_s = 0;  // process start to the first judged result
};

nlohmann::json to_json(const FunctionResult& r, const FunctionUnderTest& f);
nlohmann::json results_document(const RunInfo& run, const DeviceInfo& device,
                                const std::vector<std::pair<const FunctionUnderTest*, FunctionResult>>& results);

// Writes beside the target (PATH.tmp.PID), flushes it to the disk and renames it over the
// target: an interrupted run, or a machine that loses power, leaves the old file (or none),
// never half of a new one. The temporary file does not outlive its writer: a signal that ends
// the process removes it (remove_temporary_files_on_signal), and one left by a process that
// died without running a handler (SIGKILL, a crash) is removed by the next write of the same
// path, once its pid is no longer alive on this machine. Errors name the file and the errno.
// `after_partial_write` (tests only) is called with half of the content written.
void write_file_atomically(const std::filesystem::path& path, const std::string& content,
                           const std::function<void()>& after_partial_write = {});

// Handlers for SIGINT, SIGTERM and SIGHUP (where they are not ignored) that remove the
// temporary files of write_file_atomically being written, then let the signal end the process
// as it would have. Called first thing by main(); async-signal-safe (unlink only).
void remove_temporary_files_on_signal();

std::string iso_time_now();

}  // namespace sc
