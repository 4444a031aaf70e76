// shaderconf coverage: the functions the library defines that no declaration of the suite
// covers (harness/report/coverage.h), with their files and lines.
#include <cstdio>
#include <memory>

#include "harness/compile/compiler.h"
#include "harness/registry/registry.h"
#include "harness/report/coverage.h"
#include "tools/commands.h"

namespace sc::tool {

Command add_coverage_command(CLI::App& app) {
  struct Opts {
    std::string library_root;
    std::vector<std::string> include_dirs;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand("coverage", "the functions the library defines that no function under test covers");
  cmd->add_option("--library-root", o->library_root, "root of the library (default: SHADERCONF_LIBRARY_ROOT, then the glsl/ of the checkout you stand in)")->check(non_empty());
  add_include_dir_option(cmd, o->include_dirs);
  return {cmd, [o] {
            const Compiler compiler(o->library_root, {}, as_paths(o->include_dirs));
            const LibraryIndex& index = compiler.library_index();
            const Coverage c = coverage_of(index, Registry::global().functions());
            std::printf("library %s: %zu .glsl files, %zu functions defined, %zu under test\n",
                        compiler.library_root().c_str(), index.files(), c.defined, c.tested);
            for (const auto& u : c.untested) std::printf("  untested  %-32s %s:%d\n", u.function.c_str(), u.file.c_str(), u.line);
            return 0;
          }};
}

}  // namespace sc::tool
