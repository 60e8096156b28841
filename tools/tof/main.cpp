// `tof`: the command line. A thin main: parse options, call tools/app, report errors.
// Every failure prints "tof: error: <file>: <where>: <what>" and exits non-zero.
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "tools/app/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"tof: time-of-flight imaging simulator and inverse solvers"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("tof ") + tof::app::version_string());
  tof::app::add_commands(app);
  try {
    app.parse(argc, argv);  // runs the sub-command
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::bad_alloc&) {
    // Sizes are checked before allocating (docs/formats.md, "Limits"); what still runs out is
    // named by the command, not by the exception's bare type.
    std::fflush(stdout);
    std::fprintf(stderr,
                 "tof: error: %s: out of memory (the machine could not give what the run asked for; "
                 "reduce the size options, docs/formats.md \"Limits\")\n",
                 argc > 1 ? argv[1] : "tof");
    return 1;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "tof: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
