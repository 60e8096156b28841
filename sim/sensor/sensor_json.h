// JSON for the "sensor" object of a rig (schema: docs/sensor.md), read with the project's
// tof::json::Fields (errors name the file and JSON pointer; unknown keys are errors), and the
// sensor block of meta.json (phi-hat, sample delays, units, layout) for the solvers.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/sensor/sensor_rig.h"

namespace tof::sensor {

// j: the "sensor" object; pointer: where it sits in the file (e.g. "/sensor"). Validates.
SensorRig sensor_rig_from_json(const nlohmann::json& j, const std::string& file,
                               const std::string& pointer = "/sensor");
nlohmann::json sensor_rig_to_json(const SensorRig& r);

SensorSettings sensor_settings_from_json(const nlohmann::json& j, const std::string& file, const std::string& pointer);
nlohmann::json sensor_settings_to_json(const SensorSettings& s);

// meta.json "sensor" block: mode, sample order and delays (s), phi-hat (re/im per m = -M..M, per
// frequency for lockin), code chips and period, radiometric factors, ADC, units.
nlohmann::json sensor_meta(const SensorRig& r, const std::vector<double>& rig_frequencies_hz,
                           const std::vector<std::vector<double>>& offsets, double hist_start_m = 0,
                           double hist_bin_width_m = 0, int hist_bins = 0);

}  // namespace tof::sensor
