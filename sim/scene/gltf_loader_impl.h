// Internal to the glTF loader: the Loader that turns a parsed tinygltf::Model into a Scene,
// shared by gltf_loader.cpp (nodes, cameras, lights), gltf_mesh.cpp (mesh primitives) and
// gltf_materials.cpp (materials, textures). Every error is a SceneError naming the file and the JSON pointer.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <tiny_gltf.h>
#include <glm/glm.hpp>

#include "sim/scene/scene.h"

namespace tof::scene::detail {

// "base/i" (a JSON pointer step).
std::string idx(const std::string& base, size_t i);
// A number as the error messages print it (%.9g).
std::string num(double v);
// "(x, y, z)" with num().
std::string vec_str(const glm::dvec3& v);
// Inside the coordinate range of scene.h, |x|, |y|, |z| <= kMaxCoordinate (false for NaN too).
bool in_range(const glm::dvec3& p);
// How an error says a point is outside that range.
extern const std::string kRangeText;

// An accessor's elements, count * ncomp values, row-major.
struct AccessorData {
  size_t count = 0;
  int ncomp = 0;
  std::vector<double> v;
};

class Loader {
 public:
  Loader(std::string path, const tinygltf::Model& m, Scene& s) : path_(std::move(path)), m_(m), s_(s) {}

  void run();

 private:
  [[noreturn]] void fail(const std::string& pointer, const std::string& msg) const {
    throw SceneError({path_, pointer}, msg);
  }
  void warn(const std::string& pointer, const std::string& msg) {
    s_.warnings.push_back(SourceLoc{path_, pointer}.str() + ": " + msg);
  }

  // Byte span [offset, offset + stride * (count - 1) + elem) of a buffer view, validated.
  const unsigned char* view_span(int view, std::uint64_t offset, std::uint64_t stride_or_0, std::uint64_t elem,
                                 std::uint64_t count, const std::string& user_ptr, std::uint64_t* stride_out) const;
  AccessorData read_accessor(int index, const std::string& user_ptr) const;
  void check_accessor_format(int index, const std::string& user_ptr, const std::vector<int>& types,
                             const std::vector<int>& components, bool require_normalized_ints, const char* what) const;

  void check_node_graph();
  void warn_unreached(const std::vector<char>& visited);
  void traverse_scene();
  void add_primitive(int node, const glm::dmat4& world, int mesh, int prim);
  AccessorData read_positions(const tinygltf::Primitive& p, const std::string& pptr, int* acc) const;
  std::vector<glm::uvec3> read_triangles(const tinygltf::Primitive& p, const std::string& pptr, int mode, int pos_acc,
                                         size_t nv) const;
  void read_normals(const tinygltf::Primitive& p, const std::string& pptr, const glm::dmat3& normal_matrix,
                    Mesh& out) const;
  void read_uvs(const tinygltf::Primitive& p, const std::string& pptr, Mesh& out) const;
  void add_camera(int node, const glm::dmat4& world);
  void add_light(int node, const glm::dmat4& world, int light);
  void convert_materials();
  void parse_material_extensions(const tinygltf::Material& gm, const std::string& mptr, Material& mat);
  int texture_for(const tinygltf::TextureInfo& info, bool srgb, const std::string& ptr);
  glm::dmat4 local_matrix(int node) const;

  std::string path_;
  const tinygltf::Model& m_;
  Scene& s_;
  std::map<std::pair<int, bool>, int> texture_cache_;  // (glTF image, sRGB) -> Scene::textures
  std::string scene_ptr_;
};

}  // namespace tof::scene::detail
