// libFuzzer target for scene::load_gltf (docs/fuzzing.md). The input is written to a per-process
// temporary file (.gltf or .glb alike: the loader detects GLB by its magic bytes) and loaded.
// A SceneError is the normal outcome for a bad file; anything else escaping, a crash, an abort,
// a hang or a sanitizer report is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <unistd.h>

#include "sim/scene/gltf_loader.h"

namespace {

const std::string& temp_path() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/gltf_loader_fuzz." +
           std::to_string(static_cast<long>(getpid())) + ".gltf";
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = temp_path();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  if (std::fclose(f) != 0) std::abort();
  try {
    (void)tof::scene::load_gltf(path);
  } catch (const tof::scene::SceneError&) {
    // a clean rejection
  }
  // Any other exception propagates: libFuzzer reports it as an uncaught exception (abort).
  return 0;
}
