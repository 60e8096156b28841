// `tof calibrate`: the correlation code of a coded camera from a capture (CalibrateJob).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "tools/app/calibrate_job.h"
#include "tools/app/cli_options.h"

namespace tof::app {
void add_calibrate_command(CLI::App& app) {
  auto co = std::make_shared<CalibrateJob>();
  auto* cal = app.add_subcommand("calibrate",
                                 "Correlation function phi and phi-hat_m of a coded-ToF camera from a capture of one "
                                 "flat target at a known range (thesis 4.4.1)");
  cal->add_option("capture", co->input, "Correlation measurement: tof render folder or measurements pair")->required();
  cal->add_option("--range-m", co->range_m, "The target's range (half the optical path), metres")->required();
  cal->add_option("--out", co->out, "Code file to write (phi.json), read by tof solve --code")->required();
  cal->add_option("--harmonics", co->harmonics, "Omega (default: the capture's phi-hat size, else (N - 1) / 2)");
  cal->callback([co] {
    const CalibrateSummary c = run_calibrate_job(*co);
    std::printf("calibrated %s: %d pixels, N = %d samples, Omega = %d; gain %.6g, residual rms %.6g; wrote %s\n",
                co->input.c_str(), c.pixels, c.samples, c.harmonics, c.gain, c.residual, co->out.c_str());
  });
}

}  // namespace tof::app
