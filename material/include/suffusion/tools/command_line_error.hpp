#pragma once
// How every executable ends on a command line it cannot run: --help and --version print and exit
// 0; anything else is one line on stderr, "TOOL: --option: reason (see --help)", and exit 2.

#include <CLI/CLI.hpp>

#include <iostream>
#include <string>

namespace suffusion::tools
{
inline int command_line_exit(const CLI::App &app, const CLI::ParseError &error, const std::string &tool,
                             bool print = true)
{
  if (error.get_exit_code() == 0)
    return app.exit(error, print ? std::cout : std::cerr, std::cerr);
  if (print)
    std::cerr << tool << ": " << error.what() << " (see --help)\n";
  return 2;
}
}  // namespace suffusion::tools
