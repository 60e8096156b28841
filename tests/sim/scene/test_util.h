// Shared helpers of the scene tests: independent JSON reading of glTF/GLB files, temporary
// folders, and SceneError assertions.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/scene/gltf_loader.h"

namespace tof::scene::test {

namespace fs = std::filesystem;
using json = nlohmann::json;

inline std::string data_dir() { return std::string(TOF_TEST_DATA_DIR) + "/gltf/"; }
inline std::string scenes_dir() { return std::string(TOF_SCENES_DIR) + "/"; }

inline std::vector<unsigned char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::string& path, const std::vector<unsigned char>& b) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

inline void write_text(const std::string& path, const std::string& s) {
  std::ofstream out(path, std::ios::binary);
  out << s;
}

inline std::uint32_t le32(const unsigned char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// The JSON of a .gltf or .glb, parsed here independently of the loader (GLB layout: 12-byte
// header, then chunk 0 = JSON, glTF 2.0 spec sec. 4.4).
inline json read_json(const std::string& path) {
  const auto b = read_bytes(path);
  if (b.size() >= 20 && std::memcmp(b.data(), "glTF", 4) == 0) {
    const std::uint32_t len = le32(&b[12]);
    return json::parse(b.begin() + 20, b.begin() + 20 + len);
  }
  return json::parse(b.begin(), b.end());
}

// A fresh empty folder under the system temp dir, removed at destruction.
struct TempDir {
  fs::path path;
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = fs::temp_directory_path() /
           ("tof_scene_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

// Loads `path` and expects a SceneError whose what() starts with "path: pointer" (pointer
// followed by ": "), and contains `fragment`.
inline void expect_error(const std::string& path, const std::string& pointer, const std::string& fragment = "") {
  try {
    (void)load_gltf(path);
    ADD_FAILURE() << path << ": loaded, expected an error at '" << pointer << "'";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    const std::string prefix = pointer.empty() ? path + ": " : path + ": " + pointer + ": ";
    EXPECT_EQ(what.rfind(prefix, 0), 0u) << "what(): " << what << "\nexpected prefix: " << prefix;
    EXPECT_EQ(e.where().pointer, pointer) << what;
    if (!fragment.empty()) {
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a SceneError: " << e.what();
  }
}

// Every undirected edge (by vertex position) of the mesh is used by exactly two triangles in
// opposite directions: a closed, consistently oriented surface.
inline bool closed_and_oriented(const Mesh& m) {
  using P = std::tuple<float, float, float>;
  std::map<std::pair<P, P>, int> directed;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 a = m.positions[t[k]], b = m.positions[t[(k + 1) % 3]];
      ++directed[{P(a.x, a.y, a.z), P(b.x, b.y, b.z)}];
    }
  for (const auto& [e, n] : directed) {
    auto rev = directed.find({e.second, e.first});
    if (n != 1 || rev == directed.end() || rev->second != 1) return false;
  }
  return true;
}

}  // namespace tof::scene::test
