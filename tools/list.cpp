// shaderconf list: the functions under test, the files the library places them in and what
// their inputs cover. The library is the one `run` judges by default.
#include <cstdio>
#include <memory>
#include <string>

#include "harness/compile/compiler.h"
#include "harness/registry/placement.h"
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
            const Compiler library({}, "off");
            check_filter(*filter, library);
            for (const auto* f : Registry::global().match(*filter, library)) {
              if (!*inputs) {
                // A declaration the library does not define is listed with why, as `run` judges it.
                const Placement p = place(*f, library);
                const std::string note = p.kind == Placement::judged  ? f->domain_note
                                         : p.kind == Placement::missing ? "missing: " + p.why
                                                                        : "error: " + p.why;
                std::printf("%-16s %-22s %s\n", f->name().c_str(), p.kind == Placement::judged ? p.f.file.c_str() : "-",
                            note.c_str());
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
