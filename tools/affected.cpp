// shaderconf affected: the functions under test, and the ctest selections, whose kernels
// include files a change touched (harness/report/affected.h).
#include <algorithm>
#include <cstdio>
#include <memory>

#include "harness/core/error.h"
#include "harness/report/affected.h"
#include "tools/commands.h"

namespace sc::tool {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct AffectedOptions {
  std::vector<std::string> paths, include_dirs;
  std::string since, library_root, print = "all";
};

int affected_command(const AffectedOptions& o) {
  if (o.paths.empty() == o.since.empty())
    throw Error("affected: give either changed paths or --since REV");
  const Affected a = affected_of(o.since, o.paths, o.library_root, o.include_dirs, o.print == "all");
  if (o.print == "functions") {
    for (const auto& id : a.ids) std::printf("%s\n", id.c_str());
  } else if (o.print == "filter") {
    std::printf("%s\n", a.filter().c_str());
  } else if (o.print == "regex") {
    std::printf("%s\n", a.ctest_regex().c_str());
  } else if (o.print == "labels") {
    std::printf("%s\n", a.label_regex().c_str());
  } else {
    std::string fns;
    for (const auto& id : a.ids) fns += " " + id;
    std::printf("functions:%s\n", a.ids.empty() ? " (none)" : fns.c_str());
    if (a.all) std::printf("  (all: the harness changed)\n");
    if (!a.ids.empty()) {
      std::printf("shaderconf run --filter '%s'\n", a.filter().c_str());
      std::printf("ctest -R '%s'\n", a.ctest_regex().c_str());
      std::printf("ctest -L '%s'\n", a.label_regex().c_str());
    }
  }
  return 0;
}

}  // namespace

Command add_affected_command(CLI::App& app) {
  auto o = std::make_shared<AffectedOptions>();
  auto* cmd = app.add_subcommand("affected", "the functions and tests whose kernels include changed files");
  cmd->add_option("paths", o->paths, "changed files (library-relative, or paths in the checkout)");
  cmd->add_option("--since", o->since, "the files changed since this git revision (and in the working tree)");
  cmd->add_option("--library-root", o->library_root, "root of the library (default: SHADERCONF_LIBRARY_ROOT, then the glsl/ of the checkout you stand in)")
      ->check(non_empty());
  add_include_dir_option(cmd, o->include_dirs);
  cmd->add_option("--print", o->print, "all, or only one of: functions, filter, regex, labels (for scripts)")
      ->check(CLI::IsMember({"all", "functions", "filter", "regex", "labels"}));
  return {cmd, [o] { return affected_command(*o); }};
}

}  // namespace sc::tool
