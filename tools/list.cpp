// shaderconf list: the functions under test, their files and what their inputs cover.
#include <cstdio>
#include <memory>

#include "harness/registry/registry.h"
#include "tools/commands.h"

namespace sc::tool {

Command add_list_command(CLI::App& app) {
  auto filter = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("list", "list the functions under test");
  cmd->add_option("--filter", *filter, "comma-separated globs")->check(non_empty());
  return {cmd, [filter] {
            check_filter(*filter);
            for (const auto* f : Registry::global().match(*filter))
              std::printf("%-16s %-22s %s\n", f->name().c_str(), f->file.c_str(), f->domain_note.c_str());
            return 0;
          }};
}

}  // namespace sc::tool
