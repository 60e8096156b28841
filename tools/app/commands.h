// Sub-commands of `tof`, registered on a CLI11 app (kept out of main so tests can drive them).
#pragma once

namespace CLI {
class App;
}

#include "tools/app/version.h"  // version_string(), for main

namespace tof::app {

// Registers render, eval, bench. Each sub-command's work runs as its CLI11 callback during
// App::parse and throws on failure (std::exception with a message naming the file).
void add_commands(CLI::App& app);

}  // namespace tof::app
