// libFuzzer target for the measurement reader (tools/io/measurement_io.h, read_measurements):
// the input is split into a measurements.json and a measurements.npy, written to a private
// temporary folder, and the folder is read. docs/fuzzing.md says how to build and run it.
//
// Input layout: 4 bytes little-endian n, then n bytes of measurements.json (n capped at what
// remains), then the rest as measurements.npy. The JSON may name further arrays
// (noise_sigma_npy, invalid_npy); measurements.npy is the only other file in the folder.
//
// Normal outcomes: a Measurement, or a std::runtime_error / std::invalid_argument whose
// message names a file of the folder (errors must be located). Findings: any other exception,
// an unlocated message (abort, so libFuzzer saves the input), crashes, sanitizer reports, hangs.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "tof/solvers/snr.h"
#include "tools/io/measurement_io.h"

namespace {

// One folder per process, removed at exit (the string is never destroyed, so the exit handler
// can still read it).
const std::string& work_dir() {
  static const std::string* dir = [] {
    auto* d = new std::string(
        (std::filesystem::temp_directory_path() / ("measurement_fuzz." + std::to_string(::getpid()))).string());
    std::filesystem::create_directories(*d);
    return d;
  }();
  static const bool cleanup = [] {
    return std::atexit([] {
             std::error_code ec;
             std::filesystem::remove_all(*dir, ec);
           }) == 0;
  }();
  (void)cleanup;
  return *dir;
}

void write(const std::string& path, const std::uint8_t* data, std::size_t n) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n));
  if (!out) std::abort();  // the harness itself failed (disk full?): not a finding of the reader
}

[[noreturn]] void finding(const char* what, const std::string& message) {
  std::fprintf(stderr, "measurement_fuzz: %s: %s\n", what, message.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 4) return 0;
  std::size_t n = data[0] | (data[1] << 8) | (data[2] << 16) | (static_cast<std::size_t>(data[3]) << 24);
  data += 4;
  size -= 4;
  if (n > size) n = size;
  const std::string& dir = work_dir();
  write(dir + "/measurements.json", data, n);
  write(dir + "/measurements.npy", data + n, size - n);
  try {
    const tof::Measurement m = tof::io::read_measurements(dir);
    // What every caller does next: the kind's fields and the per-pixel SNR.
    (void)tof::io::kind_fields_json(m).dump();
    (void)tof::solvers::signal_to_noise(m);
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).find(dir) == std::string::npos) finding("unlocated invalid_argument", e.what());
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(dir) == std::string::npos) finding("unlocated runtime_error", e.what());
  } catch (const std::exception& e) {
    finding("unexpected exception", e.what());
  }
  return 0;
}
