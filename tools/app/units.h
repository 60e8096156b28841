// Quantities given on the command line with a unit: times ("10ps", "1.5ns", "2e-9s") or
// optical path lengths ("0.003m", "3mm"). Histogram settings are stored as path length.
#pragma once

#include <cstdint>
#include <string>

namespace tof::app {

// Parses a time or a path length and returns the optical path length in metres (a time t
// becomes c t). A bare number is metres. Throws std::invalid_argument naming the text.
double parse_path_length(const std::string& text);

// Parses a random seed: a decimal integer in [0, 2^64 - 1] and nothing else (no sign, no
// fraction, no wrap-around). Throws std::invalid_argument naming `option` and the range.
std::uint64_t parse_seed(const std::string& text, const std::string& option);

}  // namespace tof::app
