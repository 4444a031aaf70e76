// The results file: versioned JSON, one record per function tested. The gate and the
// dashboards read it, so its keys only ever grow; `version` changes when one changes meaning.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/suite.h"

namespace sc {

inline constexpr int kResultsVersion = 1;

struct RunInfo {
  std::string library_root;
  std::string started;  // ISO 8601 UTC
  double wall_s = 0;
  double startup_s = 0;  // process start to the first judged result
};

nlohmann::json to_json(const FunctionResult& r, const FunctionUnderTest& f);
nlohmann::json results_document(const RunInfo& run, const DeviceInfo& device,
                                const std::vector<std::pair<const FunctionUnderTest*, FunctionResult>>& results);

// Writes beside the target and renames over it: an interrupted run leaves the old file (or
// none), never half of a new one.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

std::string iso_time_now();
const char* driver_id_name(VkDriverId id);

}  // namespace sc
