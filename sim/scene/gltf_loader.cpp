// glTF 2.0 -> scene::Scene. Parsing by tinygltf (Debian shared library); every index, range
// and value the scene depends on is validated here again (see gltf_prepass.h for the checks
// made before tinygltf runs). References: glTF 2.0 specification (Khronos, 2021), sections
// 3.5 (nodes), 3.6 (binary data), 3.7 (meshes), 3.9 (materials), 3.10 (cameras);
// KHR_lights_punctual.
#include "sim/scene/gltf_loader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>

#include <sys/stat.h>

#include <tiny_gltf.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "sim/scene/gltf_loader_impl.h"
#include "sim/scene/gltf_prepass.h"

namespace tof::scene {

namespace detail {

std::string idx(const std::string& base, size_t i) { return base + "/" + std::to_string(i); }

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string vec_str(const glm::dvec3& v) { return "(" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + ")"; }

bool in_range(const glm::dvec3& p) {
  return std::abs(p.x) <= kMaxCoordinate && std::abs(p.y) <= kMaxCoordinate && std::abs(p.z) <= kMaxCoordinate;
}

const std::string kRangeText = "outside the supported range |x|, |y|, |z| <= 1e+07 m (docs/scenes.md)";

}  // namespace detail

namespace {

using detail::idx;
using detail::num;
using detail::RawGltf;

// Largest number of values (count * components) accepted for an accessor without a bufferView
// (all zeros, possibly sparse), so that a hostile count cannot allocate unbounded memory.
constexpr std::uint64_t kMaxImplicitValues = std::uint64_t(1) << 24;

using detail::in_range;
using detail::kRangeText;
using detail::vec_str;

int component_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;  // INT and DOUBLE are not valid glTF 2.0 accessor component types
  }
}

int num_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    default: return "a matrix type";
  }
}

const char* component_name(int c) {
  switch (c) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
    default: return "an invalid component type";
  }
}

// One decoded component; `normalized` maps integers to [0, 1] / [-1, 1] (glTF 2.0 sec. 3.11).
double decode(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const double v = static_cast<std::int8_t>(p[0]);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return normalized ? v / 4294967295.0 : v;
    }
    default: return 0.0;
  }
}

}  // namespace

namespace detail {

void Loader::check_accessor_format(int index, const std::string& user_ptr, const std::vector<int>& types,
                                   const std::vector<int>& components, bool require_normalized_ints,
                                   const char* what) const {
  if (index < 0 || static_cast<size_t>(index) >= m_.accessors.size())
    fail(user_ptr, "accessor index " + std::to_string(index) + " out of range (" + std::to_string(m_.accessors.size()) +
                       " accessors)");
  const tinygltf::Accessor& a = m_.accessors[static_cast<size_t>(index)];
  const std::string ptr = idx("/accessors", static_cast<size_t>(index));
  if (std::find(types.begin(), types.end(), a.type) == types.end())
    fail(ptr, std::string(what) + " accessor has type " + type_name(a.type) + ", expected " + type_name(types.front()));
  if (std::find(components.begin(), components.end(), a.componentType) == components.end())
    fail(ptr, std::string(what) + " accessor has componentType " + component_name(a.componentType) + " (" +
                  std::to_string(a.componentType) + "), not allowed here");
  if (require_normalized_ints && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !a.normalized)
    fail(ptr, std::string(what) + " accessor with integer components must be normalized");
}

const unsigned char* Loader::view_span(int view, std::uint64_t offset, std::uint64_t stride_or_0, std::uint64_t elem,
                                       std::uint64_t count, const std::string& user_ptr,
                                       std::uint64_t* stride_out) const {
  if (view < 0 || static_cast<size_t>(view) >= m_.bufferViews.size())
    fail(user_ptr + "/bufferView", "bufferView index " + std::to_string(view) + " out of range");
  const tinygltf::BufferView& bv = m_.bufferViews[static_cast<size_t>(view)];
  const std::string vptr = idx("/bufferViews", static_cast<size_t>(view));
  if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= m_.buffers.size())
    fail(vptr + "/buffer", "buffer index out of range");
  const tinygltf::Buffer& buf = m_.buffers[static_cast<size_t>(bv.buffer)];
  if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
    fail(vptr,
         "byte range exceeds buffer " + std::to_string(bv.buffer) + " (" + std::to_string(buf.data.size()) + " bytes)");
  const std::uint64_t stride = stride_or_0 ? stride_or_0 : elem;
  if (stride < elem)
    fail(vptr + "/byteStride", "byteStride " + std::to_string(stride) + " is smaller than the " + std::to_string(elem) +
                                   "-byte element of " + user_ptr);
  // Required extent: byteOffset + stride * (count - 1) + element size <= byteLength
  // (glTF 2.0 sec. 3.6.2.4). Overflow-safe: count and stride are checked against the view first.
  const std::uint64_t len = bv.byteLength;
  bool ok = count >= 1 && offset <= len && elem <= len - offset;
  if (ok && count > 1) ok = (count - 1) <= (len - offset - elem) / stride;
  if (!ok) {
    const long double need =
        static_cast<long double>(offset) + static_cast<long double>(stride) * (count ? count - 1 : 0) + elem;
    fail(user_ptr, "needs " + std::to_string(static_cast<unsigned long long>(need)) + " bytes (byteOffset " +
                       std::to_string(offset) + ", stride " + std::to_string(stride) + ", count " +
                       std::to_string(count) + ") but bufferView " + std::to_string(view) + " has byteLength " +
                       std::to_string(len));
  }
  *stride_out = stride;
  return buf.data.data() + bv.byteOffset + offset;
}

AccessorData Loader::read_accessor(int index, const std::string& user_ptr) const {
  if (index < 0 || static_cast<size_t>(index) >= m_.accessors.size())
    fail(user_ptr, "accessor index " + std::to_string(index) + " out of range");
  const tinygltf::Accessor& a = m_.accessors[static_cast<size_t>(index)];
  const std::string ptr = idx("/accessors", static_cast<size_t>(index));
  const int csize = component_size(a.componentType);
  const int ncomp = num_components(a.type);
  if (csize == 0) fail(ptr + "/componentType", "invalid componentType " + std::to_string(a.componentType));
  if (ncomp == 0) fail(ptr + "/type", "invalid type");
  if (a.count < 1) fail(ptr + "/count", "count must be >= 1");
  AccessorData out;
  out.count = a.count;
  out.ncomp = ncomp;
  const std::uint64_t elem = static_cast<std::uint64_t>(csize) * ncomp;
  if (a.bufferView >= 0) {
    if (static_cast<size_t>(a.bufferView) >= m_.bufferViews.size())
      fail(ptr + "/bufferView", "bufferView index " + std::to_string(a.bufferView) + " out of range");
    std::uint64_t stride = 0;
    const unsigned char* base =
        view_span(a.bufferView, a.byteOffset, m_.bufferViews[static_cast<size_t>(a.bufferView)].byteStride, elem,
                  a.count, ptr, &stride);
    out.v.resize(a.count * static_cast<size_t>(ncomp));
    // Matrix columns are 4-byte aligned (sec. 3.6.2.4); only MAT2/MAT3 of 1- or 2-byte
    // components have padding, which this loader never reads for geometry.
    for (size_t e = 0; e < a.count; ++e)
      for (int c = 0; c < ncomp; ++c)
        out.v[e * ncomp + c] =
            decode(base + e * stride + static_cast<size_t>(c) * csize, a.componentType, a.normalized);
  } else {
    if (a.count > kMaxImplicitValues / static_cast<std::uint64_t>(ncomp))
      fail(ptr + "/count", "accessor without bufferView has count " + std::to_string(a.count) + " (at most " +
                               std::to_string(kMaxImplicitValues / ncomp) + " supported)");
    out.v.assign(a.count * static_cast<size_t>(ncomp), 0.0);  // sec. 3.6.2.3: zeros
  }
  if (a.sparse.isSparse) {
    // Sparse substitution (sec. 3.6.2.3): values[k] replaces element indices[k].
    const std::string sptr = ptr + "/sparse";
    if (a.sparse.count < 1 || static_cast<size_t>(a.sparse.count) > a.count)
      fail(sptr + "/count",
           "sparse count " + std::to_string(a.sparse.count) + " not in [1, " + std::to_string(a.count) + "]");
    const int ict = a.sparse.indices.componentType;
    if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(sptr + "/indices/componentType", "must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
    if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0) fail(sptr, "negative byteOffset");
    const auto n = static_cast<std::uint64_t>(a.sparse.count);
    std::uint64_t istride = 0, vstride = 0;
    const unsigned char* ib =
        view_span(a.sparse.indices.bufferView, static_cast<std::uint64_t>(a.sparse.indices.byteOffset), 0,
                  static_cast<std::uint64_t>(component_size(ict)), n, sptr + "/indices", &istride);
    const unsigned char* vb =
        view_span(a.sparse.values.bufferView, static_cast<std::uint64_t>(a.sparse.values.byteOffset), 0, elem, n,
                  sptr + "/values", &vstride);
    for (std::uint64_t k = 0; k < n; ++k) {
      const auto target = static_cast<std::uint64_t>(decode(ib + k * istride, ict, false));
      if (target >= a.count)
        fail(sptr + "/indices", "sparse index " + std::to_string(target) + " >= count " + std::to_string(a.count));
      for (int c = 0; c < ncomp; ++c)
        out.v[target * ncomp + c] =
            decode(vb + k * vstride + static_cast<size_t>(c) * csize, a.componentType, a.normalized);
    }
  }
  return out;
}

glm::dmat4 Loader::local_matrix(int node) const {
  const tinygltf::Node& n = m_.nodes[static_cast<size_t>(node)];
  const std::string ptr = idx("/nodes", static_cast<size_t>(node));
  auto finite = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) fail(ptr + "/matrix", "must have 16 numbers");
    if (!finite(n.matrix)) fail(ptr + "/matrix", "non-finite value");
    return glm::make_mat4(n.matrix.data());  // column-major, as glTF stores it
  }
  glm::dmat4 t(1.0), r(1.0), sc(1.0);
  if (!n.translation.empty()) {
    if (n.translation.size() != 3 || !finite(n.translation)) fail(ptr + "/translation", "must be 3 finite numbers");
    t = glm::translate(glm::dmat4(1.0), glm::make_vec3(n.translation.data()));
  }
  if (!n.rotation.empty()) {
    if (n.rotation.size() != 4 || !finite(n.rotation)) fail(ptr + "/rotation", "must be 4 finite numbers");
    // glTF quaternions are (x, y, z, w); glm::dquat's constructor takes (w, x, y, z).
    glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    const double len = glm::length(q);
    if (!(len > 1e-12)) fail(ptr + "/rotation", "zero-length quaternion");
    r = glm::mat4_cast(q / len);
  }
  if (!n.scale.empty()) {
    if (n.scale.size() != 3 || !finite(n.scale)) fail(ptr + "/scale", "must be 3 finite numbers");
    sc = glm::scale(glm::dmat4(1.0), glm::make_vec3(n.scale.data()));
  }
  return t * r * sc;  // M = T * R * S (sec. 3.5.3)
}

void Loader::check_node_graph() {
  // Iterative depth-first search over every node's children (whatever the scenes say):
  // colour 1 = on the current path, 2 = finished. An edge to a node on the path closes a cycle.
  const size_t n = m_.nodes.size();
  std::vector<char> colour(n, 0);
  struct Frame {
    size_t node;
    size_t next;
  };
  for (size_t start = 0; start < n; ++start) {
    if (colour[start]) continue;
    std::vector<Frame> path{{start, 0}};
    colour[start] = 1;
    while (!path.empty()) {
      Frame& f = path.back();
      const auto& children = m_.nodes[f.node].children;
      if (f.next == children.size()) {
        colour[f.node] = 2;
        path.pop_back();
        continue;
      }
      const size_t c = f.next++;
      const int ch = children[c];
      const std::string cptr = idx(idx("/nodes", f.node) + "/children", c);
      if (ch < 0 || static_cast<size_t>(ch) >= n)
        fail(cptr, "node index " + std::to_string(ch) + " out of range (" + std::to_string(n) + " nodes)");
      const auto chu = static_cast<size_t>(ch);
      if (colour[chu] == 1) {
        std::string cycle;
        bool on = false;
        for (const Frame& g : path) {
          on = on || g.node == chu;
          if (on) cycle += std::to_string(g.node) + " -> ";
        }
        fail(cptr, "node cycle " + cycle + std::to_string(chu) +
                       " (the node hierarchy must be a forest, glTF 2.0 sec. 3.5.1)");
      }
      if (colour[chu] == 0) {
        colour[chu] = 1;
        path.push_back({chu, 0});
      }
    }
  }
}

void Loader::warn_unreached(const std::vector<char>& visited) {
  std::string list;
  size_t count = 0;
  for (size_t i = 0; i < m_.nodes.size(); ++i) {
    const tinygltf::Node& nd = m_.nodes[i];
    if (visited[i] || (nd.mesh < 0 && nd.camera < 0 && !nd.extensions.count("KHR_lights_punctual"))) continue;
    if (++count <= 8)
      list += (list.empty() ? "" : ", ") + idx("/nodes", i) +
              (nd.mesh >= 0     ? " (mesh)"
               : nd.camera >= 0 ? " (camera)"
                                : " (light)");
  }
  if (count == 0) return;
  if (count > 8) list += " and " + std::to_string(count - 8) + " more";
  warn(scene_ptr_, std::to_string(count) +
                       " node(s) with content are not in the rendered scene and are "
                       "ignored: " +
                       list);
}

void Loader::traverse_scene() {
  check_node_graph();
  std::vector<int> roots;
  if (m_.defaultScene >= 0 || !m_.scenes.empty()) {
    const int si = m_.defaultScene >= 0 ? m_.defaultScene : 0;
    if (static_cast<size_t>(si) >= m_.scenes.size())
      fail("/scene",
           "scene index " + std::to_string(si) + " out of range (" + std::to_string(m_.scenes.size()) + " scenes)");
    roots = m_.scenes[static_cast<size_t>(si)].nodes;
    scene_ptr_ = idx("/scenes", static_cast<size_t>(si));
  } else {
    // No scenes: every node that is nobody's child is a root.
    std::vector<char> is_child(m_.nodes.size(), 0);
    for (const auto& n : m_.nodes)
      for (int c : n.children)
        if (c >= 0 && static_cast<size_t>(c) < m_.nodes.size()) is_child[static_cast<size_t>(c)] = 1;
    for (size_t i = 0; i < m_.nodes.size(); ++i)
      if (!is_child[i]) roots.push_back(static_cast<int>(i));
  }
  for (size_t r = 0; r < roots.size(); ++r)
    if (roots[r] < 0 || static_cast<size_t>(roots[r]) >= m_.nodes.size())
      fail(idx(scene_ptr_ + "/nodes", r), "node index " + std::to_string(roots[r]) + " out of range");

  // Pre-order depth-first traversal with an explicit stack (no recursion limit); each node may
  // be reached once (glTF requires the node graph to be a forest, sec. 3.5.1).
  std::vector<char> visited(m_.nodes.size(), 0);
  struct Item {
    int node;
    glm::dmat4 parent;
    std::string ptr;
  };
  std::vector<Item> stack;
  for (size_t r = roots.size(); r-- > 0;) stack.push_back({roots[r], glm::dmat4(1.0), idx(scene_ptr_ + "/nodes", r)});
  while (!stack.empty()) {
    Item it = std::move(stack.back());
    stack.pop_back();
    const auto ni = static_cast<size_t>(it.node);
    if (visited[ni]) fail(it.ptr, "node " + std::to_string(ni) + " is reached twice (cycle or shared child)");
    visited[ni] = 1;
    const tinygltf::Node& n = m_.nodes[ni];
    const glm::dmat4 world = it.parent * local_matrix(it.node);
    const std::string nptr = idx("/nodes", ni);
    if (n.mesh >= 0) {
      if (static_cast<size_t>(n.mesh) >= m_.meshes.size()) fail(nptr + "/mesh", "mesh index out of range");
      if (n.skin >= 0) warn(nptr + "/skin", "skinning ignored (bind pose rendered)");
      const auto& mesh = m_.meshes[static_cast<size_t>(n.mesh)];
      for (size_t p = 0; p < mesh.primitives.size(); ++p) add_primitive(it.node, world, n.mesh, static_cast<int>(p));
    }
    if (n.camera >= 0) add_camera(it.node, world);
    auto lit = n.extensions.find("KHR_lights_punctual");
    if (lit != n.extensions.end()) {
      const tinygltf::Value& lv = lit->second.Get("light");
      if (!lv.IsInt()) fail(nptr + "/extensions/KHR_lights_punctual/light", "expected an integer");
      add_light(it.node, world, lv.Get<int>());
    }
    for (size_t c = n.children.size(); c-- > 0;) {
      const int ch = n.children[c];
      if (ch < 0 || static_cast<size_t>(ch) >= m_.nodes.size())
        fail(idx(nptr + "/children", c), "node index " + std::to_string(ch) + " out of range");
      stack.push_back({ch, world, idx(nptr + "/children", c)});
    }
  }
  warn_unreached(visited);
}

void Loader::add_camera(int node, const glm::dmat4& world) {
  const tinygltf::Node& n = m_.nodes[static_cast<size_t>(node)];
  const std::string nptr = idx("/nodes", static_cast<size_t>(node));
  if (static_cast<size_t>(n.camera) >= m_.cameras.size()) fail(nptr + "/camera", "camera index out of range");
  const tinygltf::Camera& c = m_.cameras[static_cast<size_t>(n.camera)];
  const std::string cptr = idx("/cameras", static_cast<size_t>(n.camera));
  if (c.type != "perspective") {
    warn(cptr, "camera of type '" + c.type + "' ignored (only perspective cameras are used)");
    return;
  }
  if (s_.camera) return;  // the first perspective camera in traversal order wins
  const auto& pc = c.perspective;
  if (!(pc.yfov >= kMinYfov && pc.yfov <= kMaxYfov))
    fail(cptr + "/perspective/yfov",
         "expected a number in [" + num(kMinYfov) + ", " + num(kMaxYfov) + "] (radians), got " + num(pc.yfov));
  if (!(pc.aspectRatio >= 0 && std::isfinite(pc.aspectRatio)))
    fail(cptr + "/perspective/aspectRatio", "expected a positive number");
  if (!(pc.znear > 0 && std::isfinite(pc.znear))) fail(cptr + "/perspective/znear", "expected a positive number");
  // Camera frame: the world matrix with scale (and shear) removed by Gram-Schmidt on the
  // columns, keeping -Z (the view direction) exact.
  const glm::dvec3 cx(world[0]), cy(world[1]), cz(world[2]);
  if (!(glm::length(cz) > 1e-12) || !(glm::length(glm::cross(cz, cx)) > 1e-12))
    fail(nptr, "camera node has a degenerate world transform");
  const glm::dvec3 z = glm::normalize(cz);
  const glm::dvec3 x = glm::normalize(cx - glm::dot(cx, z) * z);
  glm::dvec3 y = glm::cross(z, x);
  if (glm::dot(y, cy) < 0) warn(nptr, "mirrored camera transform; the mirror is dropped");
  if (!in_range(glm::dvec3(world[3])))
    fail(nptr, "places the camera at " + vec_str(glm::dvec3(world[3])) + ", " + kRangeText);
  Camera cam;
  cam.camera_to_world = glm::dmat4(glm::dvec4(x, 0), glm::dvec4(y, 0), glm::dvec4(z, 0), world[3]);
  cam.camera_to_world[3][3] = 1.0;
  cam.yfov = pc.yfov;
  cam.aspect_ratio = pc.aspectRatio;
  cam.znear = pc.znear;
  cam.loc = {path_, nptr};
  s_.camera = cam;
}

void Loader::add_light(int node, const glm::dmat4& world, int light) {
  const std::string nptr = idx("/nodes", static_cast<size_t>(node));
  if (light < 0 || static_cast<size_t>(light) >= m_.lights.size())
    fail(nptr + "/extensions/KHR_lights_punctual/light", "light index " + std::to_string(light) + " out of range");
  const tinygltf::Light& L = m_.lights[static_cast<size_t>(light)];
  const std::string lptr = idx("/extensions/KHR_lights_punctual/lights", static_cast<size_t>(light));
  auto flagged = [](const tinygltf::Value& extras) {
    if (!extras.IsObject() || !extras.Has("tof_emitter")) return false;
    const tinygltf::Value& f = extras.Get("tof_emitter");
    return f.IsBool() && f.Get<bool>();
  };
  if (!flagged(m_.nodes[static_cast<size_t>(node)].extras) && !flagged(L.extras)) {
    warn(lptr, (L.type.empty() ? std::string("light") : L.type + " light") + " of node " + nptr +
                   " ignored: only the light flagged \"extras\": {\"tof_emitter\": true} (on the "
                   "light or its node) illuminates the scene");
    return;
  }
  if (L.type == "directional")
    fail(lptr, "a directional light cannot be the ToF emitter (tof_emitter needs a point or spot light)");
  if (L.type != "point" && L.type != "spot") fail(lptr + "/type", "unknown light type '" + L.type + "'");
  if (s_.emitter) fail(nptr, "second light marked tof_emitter (the first is at " + s_.emitter->loc.pointer + ")");
  Emitter e;
  e.type = L.type == "spot" ? Emitter::Type::Spot : Emitter::Type::Point;
  const glm::dvec4 p = world * glm::dvec4(0, 0, 0, 1);
  e.position = glm::dvec3(p);
  if (!in_range(e.position)) fail(nptr, "places the light at " + vec_str(e.position) + ", " + kRangeText);
  const glm::dvec3 d = glm::dmat3(world) * glm::dvec3(0, 0, -1);  // lights point along local -Z
  if (!(glm::length(d) > 1e-12)) fail(nptr, "light node has a degenerate world transform");
  e.direction = glm::normalize(d);
  if (!(L.intensity >= 0 && L.intensity <= kMaxIntensity))
    fail(lptr + "/intensity", "expected a number in [0, " + num(kMaxIntensity) + "] (W/sr), got " + num(L.intensity));
  e.intensity = L.intensity;
  if (!L.color.empty()) {
    if (L.color.size() != 3) fail(lptr + "/color", "expected 3 numbers");
    for (size_t c = 0; c < 3; ++c)
      if (!(L.color[c] >= 0 && L.color[c] <= 1))  // KHR_lights_punctual: linear rgb in [0, 1]
        fail(idx(lptr + "/color", c), "expected a number in [0, 1], got " + num(L.color[c]));
    e.color = glm::dvec3(L.color[0], L.color[1], L.color[2]);
  }
  if (e.type == Emitter::Type::Spot) {
    const double in = L.spot.innerConeAngle, out = L.spot.outerConeAngle;
    // KHR_lights_punctual: 0 <= inner < outer <= pi/2.
    if (!(in >= 0 && in < out && out <= Emitter::kHalfPi + 1e-12))
      fail(lptr + "/spot",
           "need 0 <= innerConeAngle < outerConeAngle <= pi/2, got " + std::to_string(in) + ", " + std::to_string(out));
    e.profile = Emitter::Profile::KhrSpot;
    e.inner_cone = in;
    e.outer_cone = std::min(out, Emitter::kHalfPi);
  }
  if (L.range > 0) warn(lptr + "/range", "light range ignored (inverse-square falloff only)");
  e.loc = {path_, nptr};
  s_.emitter = e;
}

void Loader::run() {
  s_.file = path_;
  if (!m_.animations.empty())
    warn("/animations",
         std::to_string(m_.animations.size()) + " animation(s) ignored (the nodes' static transforms are rendered)");
  convert_materials();
  traverse_scene();
  size_t ntri = 0;
  for (const auto& m : s_.meshes) ntri += m.triangles.size();
  if (ntri == 0) fail(scene_ptr_, "no geometry: the scene has no triangles");
  compute_bounds(s_);
}

}  // namespace detail

namespace {

// tinygltf image callback: decode with tinygltf's stb loader, but never fail the whole parse on
// an undecodable image; the texture lookup reports it at /images/i if a material uses it.
// An image is not decoded when its header declares more than kMaxTexturePixels (so a small
// compressed file cannot make the decoder allocate gigabytes); the header is read for PNG
// (IHDR) only, other formats are bounded by stb's own 2^31-byte limit and the check on the
// decoded size in texture_for.
bool load_image(tinygltf::Image* image, const int image_idx, std::string* err, std::string* warn, int req_w, int req_h,
                const unsigned char* bytes, int size, void*) {
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (size >= 24 && std::memcmp(bytes, kPng, 8) == 0) {
    auto be32 = [](const unsigned char* p) {
      return (std::uint64_t(p[0]) << 24) | (std::uint64_t(p[1]) << 16) | (std::uint64_t(p[2]) << 8) | p[3];
    };
    const std::uint64_t w = be32(bytes + 16), h = be32(bytes + 20);
    if (w * h > kMaxTexturePixels) {
      image->image.clear();
      if (warn)
        *warn += "image[" + std::to_string(image_idx) + "] not decoded: " + std::to_string(w) + " x " +
                 std::to_string(h) + " pixels exceed the limit of " + std::to_string(kMaxTexturePixels) + "\n";
      return true;
    }
  }
  std::string e, w;
  if (!tinygltf::LoadImageData(image, image_idx, &e, &w, req_w, req_h, bytes, size, nullptr)) {
    image->image.clear();
    if (warn) *warn += "image[" + std::to_string(image_idx) + "] not decoded: " + e + "\n";
  }
  return true;
}

// tinygltf file access through read_regular_file: only regular files of bounded size are read
// (a FIFO or device named by a buffer or image URI must neither block nor fill memory).
// tinygltf looks for a URI under the file's folder and then under "." (the working directory);
// only the first is the glTF meaning of a relative URI, so paths outside base_dir do not exist.
bool fs_exists(const std::string& file, void* base_dir) {
  const std::string& base = *static_cast<const std::string*>(base_dir);
  if (!base.empty() && file.rfind(base, 0) != 0) return false;
  struct stat st {};
  return ::stat(file.c_str(), &st) == 0;  // any kind: the read then says why it is refused
}
std::string fs_expand(const std::string& file, void*) { return file; }
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& file, void*) {
  std::string why;
  if (detail::read_regular_file(file, out, &why)) return true;
  if (err) *err += why;
  return false;
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "the loader writes no files";
  return false;
}

std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  std::replace(s.begin(), s.end(), '\n', ';');
  return s;
}

}  // namespace

Scene load_gltf(const std::string& path) {
  try {
    RawGltf raw = detail::read_container(path);
    const bool valid_json = detail::prevalidate(path, raw);
    tinygltf::TinyGLTF ctx;
    ctx.SetImageLoader(load_image, nullptr);
    ctx.SetFsCallbacks(tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, &raw.base_dir});
    tinygltf::Model model;
    std::string err, warn;
    bool ok = false;
    if (raw.is_glb) {
      ok = ctx.LoadBinaryFromMemory(&model, &err, &warn, raw.bytes.data(), static_cast<unsigned int>(raw.bytes.size()),
                                    raw.base_dir);
    } else {
      ok = ctx.LoadASCIIFromString(&model, &err, &warn, raw.json_text.data(),
                                   static_cast<unsigned int>(raw.json_text.size()), raw.base_dir);
    }
    if (!ok || !valid_json) {
      std::string msg = "tinygltf: " + (err.empty() ? std::string("invalid glTF JSON") : one_line(err));
      if (!warn.empty()) msg += " (warnings: " + one_line(warn) + ")";
      throw SceneError({path, ""}, msg);
    }
    Scene scene;
    if (!warn.empty()) scene.warnings.push_back(path + ": tinygltf: " + one_line(warn));
    detail::Loader(path, model, scene).run();
    return scene;
  } catch (const SceneError&) {
    throw;
  } catch (const std::exception& e) {
    throw SceneError({path, ""}, std::string("cannot load: ") + e.what());
  }
}

}  // namespace tof::scene
