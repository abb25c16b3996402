// `vkdemo bench` and its subcommands: measurements apart from the tests (docs/benchmarks.md).
#pragma once
#include "cli/commands.h"

namespace vkdemo {

Runner addBenchCommand(CLI::App& app);
Runner addBenchRenderCommand(CLI::App& bench); // `bench render`, registered by addBenchCommand
Runner addBenchLoadCommand(CLI::App& bench);    // `bench load`, likewise
Runner addBenchHeightsCommand(CLI::App& bench); // `bench heights`, likewise
Runner addBenchBakeCommand(CLI::App& bench);    // `bench bake`, likewise

} // namespace vkdemo
