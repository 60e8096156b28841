#include "tools/app/units.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "tof/conventions.h"

namespace tof::app {

double parse_path_length(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin || !std::isfinite(v))
    throw std::invalid_argument("'" + text + "': expected a number with a unit (ps, ns, us, s, mm, m)");
  const std::string unit(end);
  double metres;
  if (unit.empty() || unit == "m")
    metres = v;
  else if (unit == "mm")
    metres = v * 1e-3;
  else if (unit == "cm")
    metres = v * 1e-2;
  else if (unit == "s")
    metres = v * kSpeedOfLight;
  else if (unit == "us")
    metres = v * 1e-6 * kSpeedOfLight;
  else if (unit == "ns")
    metres = v * 1e-9 * kSpeedOfLight;
  else if (unit == "ps")
    metres = v * 1e-12 * kSpeedOfLight;
  else if (unit == "fs")
    metres = v * 1e-15 * kSpeedOfLight;
  else
    throw std::invalid_argument("'" + text + "': unknown unit '" + unit + "' (expected ps, ns, us, s, mm, cm or m)");
  return metres;
}

std::uint64_t parse_seed(const std::string& text, const std::string& option) {
  const std::string expected =
      option + ": expected an integer in [0, 18446744073709551615] (2^64 - 1), got '" + text + "'";
  if (text.empty() || text.size() > 20) throw std::invalid_argument(expected);
  std::uint64_t v = 0;
  for (char ch : text) {
    if (ch < '0' || ch > '9') throw std::invalid_argument(expected);
    const std::uint64_t d = static_cast<std::uint64_t>(ch - '0');
    if (v > (UINT64_MAX - d) / 10) throw std::invalid_argument(expected);  // would wrap past 2^64 - 1
    v = v * 10 + d;
  }
  return v;
}

}  // namespace tof::app
