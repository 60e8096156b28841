// Measurements on disk (docs/formats.md, "Measurements"): the input of `tof solve`, `tof
// calibrate` and `tof eval`, a `tof render` folder or a measurements.npy + measurements.json
// pair (how data from a real camera comes in), and the pair `tof render` writes. The type is
// tof::Measurement (common/include/tof/measurement.h); a render folder's arrays become one by the
// camera's builder (camera/measurement.h), the same code `tof render` itself uses.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tof/measurement.h"

namespace tof::io {

// Reads `path`: a folder holding meta.json (a render; preferred when both exist), a folder
// holding measurements.json + measurements.npy, or either file of a pair. Throws
// std::runtime_error / tof::json::JsonError naming the file and JSON pointer at fault.
Measurement read_measurements(const std::string& path);

// Writes measurements.npy + measurements.json (+ noise_sigma.npy, invalid.npy when known) into
// `dir`.
void write_measurements(const std::string& dir, const Measurement& m);

// The correlation code of a calibration file written by `tof calibrate` (or any JSON object
// with period_s, sample_period_s and phi_hat {m_min, re, im}); replaces m's code.
void apply_code_file(Measurement& m, const std::string& code_path);

// phi_hat as JSON {m_min, re, im} (camera::phi_hat_from_json reads it back).
nlohmann::json phi_hat_json(const std::vector<std::complex<double>>& phi_hat);
// The kind and its fields of measurements.json (docs/formats.md): frequencies, or the code's
// period, sample period, phi-hat and offset, or the time axis.
nlohmann::json kind_fields_json(const Measurement& m);

}  // namespace tof::io
