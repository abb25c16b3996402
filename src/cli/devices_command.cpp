#include "cli/commands.h"
#include "gpu/context.h"

#include <cstdio>

namespace vkdemo {

Runner addDevicesCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("devices", "List Vulkan devices with their driver (index for --device)");
  return [cmd] {
    if (!cmd->parsed()) return;
    auto devices = listDevices();
    if (devices.empty()) std::printf("no Vulkan devices (install mesa-vulkan-drivers for lavapipe)\n");
    for (const auto& d : devices)
      std::printf("%d: %s (%s), Vulkan %s, driver %s %s%s\n", d.index, d.name.c_str(), d.type.c_str(),
                  d.apiVersion.c_str(), d.driverName.c_str(), d.driverInfo.c_str(),
                  d.vulkan13 ? "" : " [no Vulkan 1.3: not usable]");
  };
}

} // namespace vkdemo
