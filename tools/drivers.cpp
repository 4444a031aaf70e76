// shaderconf drivers: results files of several drivers side by side (harness/report/drivers.h),
// by default the committed golden/results/*.json.
#include <algorithm>
#include <cstdio>
#include <memory>

#include "harness/core/error.h"
#include "harness/report/drivers.h"
#include "harness/report/schema.h"
#include "tools/commands.h"

namespace sc::tool {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int drivers_command(const std::vector<std::string>& files) {
  std::vector<std::string> paths = files;
  const fs::path committed = checkout_dir() / "golden" / "results";
  if (paths.empty() && !fs::is_directory(committed))
    throw Error("no results files given, and this checkout has no " + committed.string() + ": name the results files");
  if (paths.empty())
    for (const auto& e : fs::directory_iterator(committed))
      if (e.path().extension() == ".json") paths.push_back(e.path().string());
  std::sort(paths.begin(), paths.end());
  std::vector<json> docs;
  for (const auto& p : paths) docs.push_back(read_results_file(p));
  std::printf("%s", driver_table_markdown(docs).c_str());
  return 0;
}

}  // namespace

Command add_drivers_command(CLI::App& app) {
  auto files = std::make_shared<std::vector<std::string>>();
  auto* cmd = app.add_subcommand("drivers", "results files of several drivers side by side (Markdown): max, p99.9, allowed set used");
  cmd->add_option("files", *files, "results files (default: the committed golden/results/*.json, one per driver)");
  return {cmd, [files] { return drivers_command(*files); }};
}

}  // namespace sc::tool
