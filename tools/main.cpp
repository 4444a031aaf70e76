// shaderconf: the command-line tool. One file per subcommand (tools/commands.h); this one
// parses the command line and turns every error into a message and exit 2.
//
//   shaderconf run | list | devices | gate | baseline update | affected | drivers | history |
//              dashboard | mutate | coverage | ci | watch     (shaderconf SUBCOMMAND --help)
//   shaderconf --version
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "generated/version.h"
#include "harness/compile/compiler.h"
#include "harness/core/error.h"
#include "harness/report/results.h"
#include "harness/vulkan/context.h"
#include "tools/commands.h"

namespace {

// One line on stderr, whatever the message holds.
void print_error(const std::string& what) {
  std::string line = what;
  while (!line.empty() && line.back() == '\n') line.pop_back();
  std::replace(line.begin(), line.end(), '\n', ' ');
  std::fprintf(stderr, "shaderconf: %s\n", line.c_str());
}

// What a bug report needs: this build and the libraries it judges with.
void print_version() {
  std::printf("shaderconf %s (commit %s)\nglslang %s\nVulkan headers %s, loader %s\n", SHADERCONF_VERSION,
              SHADERCONF_GIT_COMMIT, sc::Compiler::glslang_version().c_str(), sc::vulkan_header_version().c_str(),
              sc::vulkan_loader_version().c_str());
}

int run_main(int argc, char** argv) {
  CLI::App app{"shaderconf: conformance of the Himalaya common shader library on Vulkan drivers"};
  bool version = false;
  app.add_flag("--version", version, "print the version, the commit and the glslang and Vulkan versions");
  // The checkout a command acts on is the one it is started in (harness/core/checkout.h);
  // -C names another, as `git -C` does: every relative path is then read from there.
  std::string chdir_to;
  app.add_option("-C", chdir_to, "act as if started in DIR (its checkout, its glsl/ and golden/)")
      ->check(CLI::ExistingDirectory);
  app.require_subcommand(0, 1);

  using namespace sc::tool;
  std::vector<Command> commands;
  for (auto add : {add_run_command, add_list_command, add_devices_command, add_gate_command, add_baseline_command,
                   add_affected_command, add_drivers_command, add_dashboard_command, add_mutate_command, add_coverage_command,
                   add_ci_command, add_watch_command})
    commands.push_back(add(app));
  for (auto& c : add_history_commands(app)) commands.push_back(std::move(c));

  // Not CLI11_PARSE: it exits with CLI11's own codes (105 and up) where a usage error is 2.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == int(CLI::ExitCodes::Success)) return app.exit(e);  // --help
    print_error(e.what() + std::string(" (see --help)"));
    return 2;
  }
  if (!chdir_to.empty()) std::filesystem::current_path(chdir_to);
  if (version) {
    print_version();
    return 0;
  }
  const auto chosen = std::find_if(commands.begin(), commands.end(), [](const auto& c) { return bool(*c.app); });
  if (chosen == commands.end()) {
    print_error("a subcommand is required (see --help)");
    return 2;
  }
  return chosen->run();
}

}  // namespace

int main(int argc, char** argv) {
  sc::remove_temporary_files_on_signal();
  int rc = 2;
  // Every error is exit 2 and a message, never an abort: sc::Error is the harness's own,
  // anything else (nlohmann's type errors, std::bad_alloc, filesystem errors) is a bug to
  // report but still not a core dump.
  try {
    rc = run_main(argc, argv);
  } catch (const sc::Error& e) {
    std::fprintf(stderr, "shaderconf: %s\n", e.what());
  } catch (const std::exception& e) {
    print_error(e.what());
  } catch (...) {
    print_error("an unknown exception");
  }
  sc::exit_process(rc);
}
