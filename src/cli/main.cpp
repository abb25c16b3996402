// vkdemo: surface detail without geometry — normal maps, bump, parallax, displacement.
#include "cli/commands.h"
#include "core/image_io.h"

#include <cstdio>
#include <exception>
#include <vector>

int main(int argc, char** argv) {
  CLI::App app{"vkdemo — normal, bump, parallax and displacement mapping on Vulkan (SPEC.md).\n"
               "Commands below; see 'vkdemo COMMAND --help'."};
  app.require_subcommand(1);
  std::vector<vkdemo::Runner> runners = {
      vkdemo::addNormalsCommand(app),
      vkdemo::addDevicesCommand(app),
      vkdemo::addBenchCommand(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& run : runners) run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vkdemo: %s\n", e.what());
    return 1;
  }
  return 0;
}
