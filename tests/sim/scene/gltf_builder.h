// A tiny glTF writer for tests: accumulates accessors in one external .bin buffer and writes
// "<name>.gltf" + "<name>.bin" into a folder. Only what the tests need.
#pragma once

#include <cstring>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace tof::scene::test {

struct GltfBuilder {
  json doc = {{"asset", {{"version", "2.0"}}},
              {"scene", 0},
              {"scenes", json::array({json{{"nodes", json::array()}}})},
              {"nodes", json::array()},
              {"meshes", json::array()},
              {"accessors", json::array()},
              {"bufferViews", json::array()}};
  std::vector<unsigned char> bin;

  int view(const void* data, std::size_t n) {
    while (bin.size() % 4) bin.push_back(0);
    const std::size_t off = bin.size();
    bin.resize(off + n);
    std::memcpy(bin.data() + off, data, n);
    doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", off}, {"byteLength", n}});
    return static_cast<int>(doc["bufferViews"].size()) - 1;
  }
  int accessor(int view_index, int component_type, std::size_t count, const char* type) {
    doc["accessors"].push_back(
        {{"bufferView", view_index}, {"componentType", component_type}, {"count", count}, {"type", type}});
    return static_cast<int>(doc["accessors"].size()) - 1;
  }
  int vec3(const std::vector<glm::vec3>& v) { return accessor(view(v.data(), v.size() * 12), 5126, v.size(), "VEC3"); }
  int vec2(const std::vector<glm::vec2>& v) { return accessor(view(v.data(), v.size() * 8), 5126, v.size(), "VEC2"); }
  template <typename T>
  int indices(const std::vector<T>& v) {
    const int ct = sizeof(T) == 1 ? 5121 : sizeof(T) == 2 ? 5123 : 5125;
    return accessor(view(v.data(), v.size() * sizeof(T)), ct, v.size(), "SCALAR");
  }
  // A mesh with one primitive; returns the mesh index.
  int mesh(int position, int index = -1, int normal = -1, int material = -1, int mode = -1, int uv = -1) {
    json p = {{"attributes", {{"POSITION", position}}}};
    if (index >= 0) p["indices"] = index;
    if (normal >= 0) p["attributes"]["NORMAL"] = normal;
    if (uv >= 0) p["attributes"]["TEXCOORD_0"] = uv;
    if (material >= 0) p["material"] = material;
    if (mode >= 0) p["mode"] = mode;
    doc["meshes"].push_back({{"primitives", json::array({p})}});
    return static_cast<int>(doc["meshes"].size()) - 1;
  }
  // Adds a node (a root of scene 0 when `root`); returns its index.
  int node(json n, bool root = true) {
    doc["nodes"].push_back(std::move(n));
    const int i = static_cast<int>(doc["nodes"].size()) - 1;
    if (root) doc["scenes"][0]["nodes"].push_back(i);
    return i;
  }
  // Writes dir/name.gltf and dir/name.bin; returns the .gltf path.
  std::string write(const TempDir& dir, const std::string& name) {
    if (!bin.empty()) {
      while (bin.size() % 4) bin.push_back(0);
      doc["buffers"] = json::array({json{{"uri", name + ".bin"}, {"byteLength", bin.size()}}});
      write_bytes(dir.file(name + ".bin"), bin);
    }
    write_text(dir.file(name + ".gltf"), doc.dump(1));
    return dir.file(name + ".gltf");
  }
};

// One triangle (0,0,0), (1,0,0), (0,1,0): counter-clockwise seen from +Z.
inline std::vector<glm::vec3> unit_triangle() { return {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}; }

}  // namespace tof::scene::test
