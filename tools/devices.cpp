// shaderconf devices: the Vulkan devices the loader sees, as --device names them.
#include <cstdio>

#include "harness/vulkan/context.h"
#include "tools/commands.h"

namespace sc::tool {

Command add_devices_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("devices", "list the Vulkan devices the loader sees");
  return {cmd, [] {
            for (const auto& d : Context::list_devices()) std::printf("%s\n", d.c_str());
            return 0;
          }};
}

}  // namespace sc::tool
