// Each command registers its subcommand (options bound to its own settings) and runs when chosen.
#pragma once
#include <CLI/CLI.hpp>

#include <functional>

namespace vkdemo {

using Runner = std::function<void()>;

Runner addNormalsCommand(CLI::App& app);
Runner addBakeCommand(CLI::App& app);
Runner addHeightsCommand(CLI::App& app);
Runner addDevicesCommand(CLI::App& app);
Runner addMaterialCommand(CLI::App& app);
Runner addTangentsCommand(CLI::App& app);
Runner addBenchCommand(CLI::App& app);
Runner addCompareReportCommand(CLI::App& app);
Runner addBenchRenderCommand(CLI::App& bench); // `bench render`, registered by addBenchCommand
Runner addBenchLoadCommand(CLI::App& bench);    // `bench load`, likewise
Runner addBenchHeightsCommand(CLI::App& bench); // `bench heights`, likewise
Runner addBenchBakeCommand(CLI::App& bench);    // `bench bake`, likewise

} // namespace vkdemo
