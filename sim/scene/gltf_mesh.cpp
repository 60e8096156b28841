// glTF 2.0 mesh primitives -> scene::Mesh (glTF 2.0 specification, section 3.7): the POSITION,
// NORMAL and TEXCOORD_0 attributes, the triangles of the three surface modes, the node's world
// transform. Every index and value is checked and a failure names its JSON pointer.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <tiny_gltf.h>
#include <glm/mat3x3.hpp>

#include "sim/scene/gltf_loader_impl.h"

namespace tof::scene::detail {

// POSITION of a primitive (VEC3 float, finite, inside the coordinate bound); its accessor in *acc.
AccessorData Loader::read_positions(const tinygltf::Primitive& p, const std::string& pptr, int* acc) const {
  auto pos_it = p.attributes.find("POSITION");
  if (pos_it == p.attributes.end()) fail(pptr + "/attributes", "missing POSITION attribute");
  const int pos_acc = pos_it->second;
  *acc = pos_acc;
  const std::string pos_user = pptr + "/attributes/POSITION";
  check_accessor_format(pos_acc, pos_user, {TINYGLTF_TYPE_VEC3}, {TINYGLTF_COMPONENT_TYPE_FLOAT}, false, "POSITION");
  const AccessorData pos = read_accessor(pos_acc, pos_user);
  for (size_t k = 0; k < pos.v.size(); ++k) {
    if (!std::isfinite(pos.v[k]))
      fail(idx("/accessors", static_cast<size_t>(pos_acc)),
           "non-finite POSITION component at element " + std::to_string(k / 3));
    if (std::abs(pos.v[k]) > kMaxCoordinate)
      fail(idx("/accessors", static_cast<size_t>(pos_acc)),
           "POSITION component " + num(pos.v[k]) + " at element " + std::to_string(k / 3) + " is outside [-" +
               num(kMaxCoordinate) + ", " + num(kMaxCoordinate) + "] m");
  }

  return pos;
}

// The primitive's triangles in file order (indices or 0..nv-1; sec. 3.7.2.1 for strips and fans).
std::vector<glm::uvec3> Loader::read_triangles(const tinygltf::Primitive& p, const std::string& pptr, int mode,
                                               int pos_acc, size_t nv) const {
  std::vector<std::uint64_t> ids;
  std::string ids_ptr = idx("/accessors", static_cast<size_t>(pos_acc));
  if (p.indices >= 0) {
    check_accessor_format(p.indices, pptr + "/indices", {TINYGLTF_TYPE_SCALAR},
                          {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
                          false, "index");
    if (m_.accessors[static_cast<size_t>(p.indices)].normalized)
      fail(idx("/accessors", static_cast<size_t>(p.indices)) + "/normalized", "index accessor must not be normalized");
    const AccessorData ia = read_accessor(p.indices, pptr + "/indices");
    ids_ptr = idx("/accessors", static_cast<size_t>(p.indices));
    ids.resize(ia.count);
    for (size_t k = 0; k < ia.count; ++k) {
      ids[k] = static_cast<std::uint64_t>(ia.v[k]);
      if (ids[k] >= nv)
        fail(ids_ptr, "index " + std::to_string(ids[k]) + " at element " + std::to_string(k) +
                          " is out of range (POSITION has " + std::to_string(nv) + " vertices)");
    }
  } else {
    ids.resize(nv);
    for (size_t k = 0; k < nv; ++k) ids[k] = k;
  }
  std::vector<glm::uvec3> tris;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (ids.size() % 3 != 0)
      fail(ids_ptr + "/count", "TRIANGLES needs a multiple of 3 vertices, got " + std::to_string(ids.size()));
    for (size_t k = 0; k + 2 < ids.size(); k += 3) tris.emplace_back(ids[k], ids[k + 1], ids[k + 2]);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    // Triangle i = (v_i, v_{i+1+i%2}, v_{i+2-i%2}).
    for (size_t k = 0; k + 2 < ids.size(); ++k) tris.emplace_back(ids[k], ids[k + 1 + k % 2], ids[k + 2 - k % 2]);
  } else {
    // Fan triangle i = (v_{i+1}, v_{i+2}, v_0).
    for (size_t k = 0; k + 2 < ids.size(); ++k) tris.emplace_back(ids[k + 1], ids[k + 2], ids[0]);
  }

  return tris;
}

// out.normals: the NORMAL attribute through the normal matrix, or area-weighted vertex normals
// of the world-space mesh where the attribute is absent or a normal has zero length.
void Loader::read_normals(const tinygltf::Primitive& p, const std::string& pptr, const glm::dmat3& normal_matrix,
                          Mesh& out) const {
  const size_t nv = out.positions.size();
  // Area-weighted vertex normals of the world-space mesh: sum of (b - a) x (c - a), normalised.
  std::vector<glm::dvec3> gen;
  auto generated = [&]() -> const std::vector<glm::dvec3>& {
    if (gen.empty()) {
      gen.assign(nv, glm::dvec3(0.0));
      for (const auto& t : out.triangles) {
        const glm::dvec3 a(out.positions[t.x]), b(out.positions[t.y]), c(out.positions[t.z]);
        const glm::dvec3 n = glm::cross(b - a, c - a);
        gen[t.x] += n;
        gen[t.y] += n;
        gen[t.z] += n;
      }
      for (auto& n : gen) {
        const double l = glm::length(n);
        n = l > 0 && std::isfinite(l) ? n / l : glm::dvec3(0.0, 0.0, 1.0);  // unused/degenerate vertex
      }
    }
    return gen;
  };
  out.normals.resize(nv);
  auto nrm_it = p.attributes.find("NORMAL");
  if (nrm_it != p.attributes.end()) {
    const std::string user = pptr + "/attributes/NORMAL";
    check_accessor_format(nrm_it->second, user, {TINYGLTF_TYPE_VEC3}, {TINYGLTF_COMPONENT_TYPE_FLOAT}, false, "NORMAL");
    const AccessorData na = read_accessor(nrm_it->second, user);
    if (na.count != nv)
      fail(idx("/accessors", static_cast<size_t>(nrm_it->second)) + "/count",
           "NORMAL count differs from POSITION count");
    for (size_t k = 0; k < nv; ++k) {
      const glm::dvec3 n = normal_matrix * glm::dvec3(na.v[3 * k], na.v[3 * k + 1], na.v[3 * k + 2]);
      const double l = glm::length(n);
      if (!std::isfinite(l))
        fail(idx("/accessors", static_cast<size_t>(nrm_it->second)),
             "non-finite NORMAL at element " + std::to_string(k));
      out.normals[k] = glm::vec3(l > 1e-30 ? n / l : generated()[k]);
    }
  } else {
    const auto& g = generated();
    for (size_t k = 0; k < nv; ++k) out.normals[k] = glm::vec3(g[k]);
  }
}

// out.uvs from TEXCOORD_0 when present (finite, inside the texture-coordinate bound).
void Loader::read_uvs(const tinygltf::Primitive& p, const std::string& pptr, Mesh& out) const {
  const size_t nv = out.positions.size();
  auto uv_it = p.attributes.find("TEXCOORD_0");
  if (uv_it != p.attributes.end()) {
    const std::string user = pptr + "/attributes/TEXCOORD_0";
    check_accessor_format(
        uv_it->second, user, {TINYGLTF_TYPE_VEC2},
        {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
        true, "TEXCOORD_0");
    const AccessorData ua = read_accessor(uv_it->second, user);
    if (ua.count != nv)
      fail(idx("/accessors", static_cast<size_t>(uv_it->second)) + "/count",
           "TEXCOORD_0 count differs from POSITION count");
    out.uvs.resize(nv);
    for (size_t k = 0; k < nv; ++k) {
      out.uvs[k] = glm::vec2(static_cast<float>(ua.v[2 * k]), static_cast<float>(ua.v[2 * k + 1]));
      if (!std::isfinite(out.uvs[k].x) || !std::isfinite(out.uvs[k].y))
        fail(idx("/accessors", static_cast<size_t>(uv_it->second)),
             "non-finite TEXCOORD_0 at element " + std::to_string(k));
      if (std::abs(out.uvs[k].x) > kMaxTexcoord || std::abs(out.uvs[k].y) > kMaxTexcoord)
        fail(idx("/accessors", static_cast<size_t>(uv_it->second)),
             "TEXCOORD_0 (" + num(out.uvs[k].x) + ", " + num(out.uvs[k].y) + ") at element " + std::to_string(k) +
                 " is outside [-" + num(kMaxTexcoord) + ", " + num(kMaxTexcoord) + "]");
    }
  }
}

void Loader::add_primitive(int node, const glm::dmat4& world, int mesh_index, int prim_index) {
  const tinygltf::Mesh& gm = m_.meshes[static_cast<size_t>(mesh_index)];
  const tinygltf::Primitive& p = gm.primitives[static_cast<size_t>(prim_index)];
  const std::string pptr =
      idx(idx("/meshes", static_cast<size_t>(mesh_index)) + "/primitives", static_cast<size_t>(prim_index));
  const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
    static const char* names[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
    const std::string name = mode >= 0 && mode < 4 ? names[mode] : "unknown";
    fail(pptr + "/mode", "primitive mode " + std::to_string(mode) + " (" + name +
                             ") is not supported: only TRIANGLES (4), TRIANGLE_STRIP (5) and "
                             "TRIANGLE_FAN (6) describe surfaces");
  }
  if (!p.targets.empty()) warn(pptr + "/targets", "morph targets ignored");
  int pos_acc = -1;
  const AccessorData pos = read_positions(p, pptr, &pos_acc);
  const size_t nv = pos.count;
  std::vector<glm::uvec3> tris = read_triangles(p, pptr, mode, pos_acc, nv);

  const glm::dmat3 lin(world);
  const double det = glm::determinant(lin);
  if (!(std::abs(det) > 1e-300) || !std::isfinite(det)) {
    warn(pptr, "node " + std::to_string(node) + " has a singular world transform; primitive skipped");
    return;
  }
  const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(lin));  // n' = (M^-1)^T n
  if (det < 0)  // a mirroring transform reverses the winding; restore counter-clockwise fronts
    for (auto& t : tris) std::swap(t.y, t.z);

  Mesh out;
  out.name = gm.name;
  out.object_id = node;
  out.loc = {path_, pptr};
  out.triangles = std::move(tris);
  out.positions.resize(nv);
  for (size_t k = 0; k < nv; ++k) {
    const glm::dvec4 w = world * glm::dvec4(pos.v[3 * k], pos.v[3 * k + 1], pos.v[3 * k + 2], 1.0);
    if (!in_range(glm::dvec3(w)))
      fail(idx("/nodes", static_cast<size_t>(node)),
           "places vertex " + std::to_string(k) + " of " + pptr + " at " + vec_str(glm::dvec3(w)) + ", " + kRangeText);
    out.positions[k] = glm::vec3(w);
  }

  read_normals(p, pptr, normal_matrix, out);
  read_uvs(p, pptr, out);

  if (p.material >= 0 && static_cast<size_t>(p.material) >= m_.materials.size())
    fail(pptr + "/material", "material index " + std::to_string(p.material) + " out of range");
  out.material = p.material;  // -1: glTF default material
  if (!out.triangles.empty()) s_.meshes.push_back(std::move(out));
}

}  // namespace tof::scene::detail
