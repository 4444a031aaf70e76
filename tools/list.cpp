// shaderconf list: the functions under test, their files and what their inputs cover.
#include <cstdio>
#include <memory>
#include <string>

#include "harness/registry/registry.h"
#include "tools/commands.h"

namespace sc::tool {

Command add_list_command(CLI::App& app) {
  auto filter = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("list", "list the functions under test");
  auto inputs = std::make_shared<bool>(false);
  cmd->add_option("--filter", *filter, "comma-separated globs")->check(non_empty());
  // What `run --inputs` takes, in its order: a value's inputs as the results file lists them.
  cmd->add_flag("--inputs", *inputs, "print each function's inputs in the order of its signature (what run --inputs takes)");
  return {cmd, [filter, inputs] {
            check_filter(*filter);
            for (const auto* f : Registry::global().match(*filter)) {
              if (!*inputs) {
                std::printf("%-16s %-22s %s\n", f->name().c_str(), f->file.c_str(), f->domain_note.c_str());
                continue;
              }
              std::string names;
              for (const auto& n : f->input_names()) names += (names.empty() ? "" : " ") + n;
              std::printf("%s: %s\n", f->name().c_str(), names.c_str());
            }
            return 0;
          }};
}

}  // namespace sc::tool
