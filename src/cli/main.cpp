// vkdemo: surface detail without geometry — normal maps, bump, parallax, displacement.
#include "cli/bench/bench_commands.h"
#include "cli/commands.h"
#include "cli/render_command.h"
#include "cli/window/window_command.h"
#include "core/io/image_io.h"
#include "core/io/output_file.h"

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  vkdemo::installTemporaryFileCleanup();
  CLI::App app{"vkdemo — normal, bump, parallax and displacement mapping on Vulkan (SPEC.md).\n"
               "Without a command: render the built-in scene offscreen, e.g. 'vkdemo --mode parallax'.\n"
               "Commands: see 'vkdemo COMMAND --help'."};
  app.require_subcommand(0, 1);
  app.footer("Compiled pipelines are kept between runs in $VKDEMO_PIPELINE_CACHE, else $XDG_CACHE_HOME/vkdemo,\n"
             "else ~/.cache/vkdemo (one file per device and driver; VKDEMO_PIPELINE_CACHE=off keeps none).");
  vkdemo::RenderOptions render;
  vkdemo::addRenderOptions(app, render);
  vkdemo::WindowOptions window;
  vkdemo::addWindowOptions(app, window);
  // Parse errors get the same one-line form as every other error (CLI11 adds "Run with --help ...").
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    std::string message = e.what();
    for (char& c : message)
      if (c == '\n') c = ' ';
    return "vkdemo: " + message + "\n";
  });
  std::vector<vkdemo::Runner> runners = {
      vkdemo::addNormalsCommand(app),
      vkdemo::addBakeCommand(app),
      vkdemo::addHeightsCommand(app),
      vkdemo::addDevicesCommand(app),
      vkdemo::addMaterialCommand(app),
      vkdemo::addTangentsCommand(app),
      vkdemo::addBenchCommand(app),
      vkdemo::addCompareReportCommand(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help is a ParseError of status 0; every other one is a mistake on the command line.
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (app.get_subcommands().empty()) {
      if (window.enabled) {
        vkdemo::runWindow(render, window);
      } else {
        vkdemo::checkWindowOptionsUnused(window);
        vkdemo::runRender(render);
      }
    }
    for (auto& run : runners) run();
  } catch (const vkdemo::UsageError& e) {
    std::fprintf(stderr, "vkdemo: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vkdemo: %s\n", e.what());
    return 1;
  }
  return 0;
}
