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
Runner addCompareReportCommand(CLI::App& app);

} // namespace vkdemo
