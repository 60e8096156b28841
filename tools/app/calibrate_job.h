// `tof calibrate`: a coded-ToF camera's correlation function phi and its Fourier coefficients
// phi-hat_m from a capture of one flat target at a known range (thesis sec. 4.4.1;
// solvers/calibrate.h estimate_correlation), written as a code file that
// `tof solve --method slo --code FILE` uses in place of the measurement's own phi-hat.
#pragma once

#include <string>

namespace tof::app {

struct CalibrateJob {
  std::string input;   // correlation measurement: render folder or measurements pair
  std::string out;     // phi.json
  double range_m = 0;  // the target's range (half the optical path), metres
  int harmonics = -1;  // Omega; < 0: the input's phi_hat size if it has one, else (N - 1) / 2
};

struct CalibrateSummary {
  int pixels = 0, samples = 0, harmonics = 0;
  double gain = 0, residual = 0;
};

// Throws std::invalid_argument / std::runtime_error naming the file or option at fault.
CalibrateSummary run_calibrate_job(const CalibrateJob& job);

}  // namespace tof::app
