// The loader against the real Khronos / Blender / bevy sample files in tests/data/gltf.
// Expected values are read from the files themselves by the independent JSON/binary reading
// in this test (accessor counts, node transforms, accessor data, PNG header), not from the
// loader.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include "test_util.h"

namespace tof::scene::test {
namespace {

struct Sample {
  const char* file;
};

const Sample kSamples[] = {
    {"AssetGenerator_PrimitiveMode_indices/Mesh_PrimitiveMode_06.gltf"},
    {"AssetGenerator_PrimitiveMode_indices/Mesh_PrimitiveMode_13.gltf"},
    {"AssetGenerator_PrimitiveMode_indices/Mesh_PrimitiveMode_14.gltf"},
    {"AssetGenerator_PrimitiveMode_indices/Mesh_PrimitiveMode_15.gltf"},
    {"AttenuationTest_transmission_volume/16_volume.gltf"},
    {"BlenderIO_hierarchy_uint8_uint32/01_vertex_count_32bit.gltf"},
    {"BlenderIO_hierarchy_uint8_uint32/02_node_hierarchy.gltf"},
    {"BlenderIO_transmission_ior/15_transmission.gltf"},
    {"BlenderIO_transmission_ior/17_ior.gltf"},
    {"Box_embedded/Box.gltf"},
    {"Cameras_embedded/Cameras.gltf"},
    {"BoxTextured_glb/BoxTextured.glb"},
    {"bevy_Cubes_lights_punctual/Cubes.glb"},
    {"bevy_DepthOfFieldExample_glb/DepthOfFieldExample.glb"},
    {"bevy_gltf_primitives_multimaterial/gltf_primitives.glb"},
};

// Column-major 4x4, as glTF stores matrices.
using Mat = std::array<double, 16>;

Mat mul(const Mat& a, const Mat& b) {
  Mat r{};
  for (int c = 0; c < 4; ++c)
    for (int rr = 0; rr < 4; ++rr)
      for (int k = 0; k < 4; ++k) r[c * 4 + rr] += a[k * 4 + rr] * b[c * 4 + k];
  return r;
}

Mat identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

// Local matrix of a node: `matrix`, else T * R * S (glTF 2.0 sec. 3.5.3). Quaternion (x, y, z, w)
// to rotation matrix: the standard formula for a unit quaternion.
Mat local(const json& n) {
  if (n.contains("matrix")) {
    Mat m{};
    for (int i = 0; i < 16; ++i) m[i] = n["matrix"][i].get<double>();
    return m;
  }
  Mat t = identity(), r = identity(), s = identity();
  if (n.contains("translation"))
    for (int i = 0; i < 3; ++i) t[12 + i] = n["translation"][i].get<double>();
  if (n.contains("scale"))
    for (int i = 0; i < 3; ++i) s[i * 5] = n["scale"][i].get<double>();
  if (n.contains("rotation")) {
    const double x = n["rotation"][0], y = n["rotation"][1], z = n["rotation"][2], w = n["rotation"][3];
    const double l = std::sqrt(x * x + y * y + z * z + w * w);
    const double a = x / l, b = y / l, c = z / l, d = w / l;
    r = {1 - 2 * (b * b + c * c),
         2 * (a * b + c * d),
         2 * (a * c - b * d),
         0,
         2 * (a * b - c * d),
         1 - 2 * (a * a + c * c),
         2 * (b * c + a * d),
         0,
         2 * (a * c + b * d),
         2 * (b * c - a * d),
         1 - 2 * (a * a + b * b),
         0,
         0,
         0,
         0,
         1};
  }
  return mul(t, mul(r, s));
}

// Visits (node index, world matrix) of the default scene (`scene`, else 0), pre-order.
void for_each_node(const json& doc, const std::function<void(int, const Mat&)>& f) {
  const int si = doc.value("scene", 0);
  std::function<void(int, const Mat&)> rec = [&](int ni, const Mat& parent) {
    const json& n = doc["nodes"][ni];
    const Mat w = mul(parent, local(n));
    f(ni, w);
    if (n.contains("children"))
      for (const auto& c : n["children"]) rec(c.get<int>(), w);
  };
  for (const auto& r : doc["scenes"][si]["nodes"]) rec(r.get<int>(), identity());
}

// Raw bytes of buffer 0 (external .bin, or the GLB BIN chunk).
std::vector<unsigned char> buffer0(const std::string& path, const json& doc) {
  const auto b = read_bytes(path);
  if (std::memcmp(b.data(), "glTF", 4) == 0) {
    const std::uint32_t jl = le32(&b[12]);
    const std::size_t start = 20 + jl + 8;
    return {b.begin() + static_cast<long>(start), b.end()};
  }
  return read_bytes(fs::path(path).parent_path() / doc["buffers"][0]["uri"].get<std::string>());
}

// Float VEC3 accessor data (tightly packed or strided).
std::vector<std::array<double, 3>> vec3s(const json& doc, const std::vector<unsigned char>& buf, int acc) {
  const json& a = doc["accessors"][acc];
  const json& v = doc["bufferViews"][a["bufferView"].get<int>()];
  const std::size_t base = v.value("byteOffset", 0) + a.value("byteOffset", 0);
  const std::size_t stride = v.value("byteStride", 0) ? v.value("byteStride", 0) : 12;
  std::vector<std::array<double, 3>> out(a["count"].get<std::size_t>());
  for (std::size_t e = 0; e < out.size(); ++e)
    for (int c = 0; c < 3; ++c) {
      float f;
      std::memcpy(&f, &buf[base + e * stride + 4 * c], 4);
      out[e][c] = f;
    }
  return out;
}

TEST(GltfSamples, CountsMatchAccessors) {
  for (const Sample& s : kSamples) {
    SCOPED_TRACE(s.file);
    const std::string path = data_dir() + s.file;
    const json doc = read_json(path);
    // Expected: for each mesh node of the default scene and each primitive, POSITION count
    // vertices and (indices count or POSITION count) / 3 triangles (all samples are TRIANGLES).
    std::size_t verts = 0, tris = 0, prims = 0;
    for_each_node(doc, [&](int ni, const Mat&) {
      const json& n = doc["nodes"][ni];
      if (!n.contains("mesh")) return;
      for (const auto& p : doc["meshes"][n["mesh"].get<int>()]["primitives"]) {
        const std::size_t nv = doc["accessors"][p["attributes"]["POSITION"].get<int>()]["count"];
        verts += nv;
        tris +=
            (p.contains("indices") ? doc["accessors"][p["indices"].get<int>()]["count"].get<std::size_t>() : nv) / 3;
        ++prims;
      }
    });
    Scene scene;
    ASSERT_NO_THROW(scene = load_gltf(path));
    std::size_t lv = 0, lt = 0;
    for (const Mesh& m : scene.meshes) {
      lv += m.positions.size();
      lt += m.triangles.size();
      EXPECT_EQ(m.normals.size(), m.positions.size());
      for (const auto& t : m.triangles)
        for (int k = 0; k < 3; ++k) ASSERT_LT(t[k], m.positions.size());
      for (const auto& nrm : m.normals) ASSERT_NEAR(glm::length(nrm), 1.0f, 1e-5f);
    }
    EXPECT_EQ(scene.meshes.size(), prims);
    EXPECT_EQ(lv, verts);
    EXPECT_EQ(lt, tris);
    EXPECT_EQ(scene.materials.size(), doc.value("materials", json::array()).size());
    EXPECT_EQ(scene.file, path);
    EXPECT_LE(scene.bounds.lo.x, scene.bounds.hi.x);
  }
}

// World positions of every vertex equal the test's own composition of the node matrices
// applied to the accessor data (TRS hierarchy in 02_node_hierarchy, TRS + scale in Cubes.glb,
// matrix hierarchy in BoxTextured.glb).
TEST(GltfSamples, WorldPositionsFollowNodeHierarchy) {
  for (const char* f : {"BlenderIO_hierarchy_uint8_uint32/02_node_hierarchy.gltf",
                        "bevy_Cubes_lights_punctual/Cubes.glb", "BoxTextured_glb/BoxTextured.glb"}) {
    SCOPED_TRACE(f);
    const std::string path = data_dir() + f;
    const json doc = read_json(path);
    const auto buf = buffer0(path, doc);
    const Scene scene = load_gltf(path);
    int checked = 0;
    for_each_node(doc, [&](int ni, const Mat& w) {
      const json& n = doc["nodes"][ni];
      if (!n.contains("mesh")) return;
      const int acc = doc["meshes"][n["mesh"].get<int>()]["primitives"][0]["attributes"]["POSITION"];
      const auto p = vec3s(doc, buf, acc);
      const Mesh* m = nullptr;
      for (const Mesh& mm : scene.meshes)
        if (mm.object_id == ni) m = &mm;
      ASSERT_NE(m, nullptr) << "node " << ni;
      ASSERT_EQ(m->positions.size(), p.size());
      for (std::size_t k = 0; k < p.size(); ++k)
        for (int r = 0; r < 3; ++r) {
          const double e = w[r] * p[k][0] + w[4 + r] * p[k][1] + w[8 + r] * p[k][2] + w[12 + r];
          ASSERT_NEAR(m->positions[k][r], e, 1e-5 * (1 + std::abs(e))) << "vertex " << k;
        }
      ++checked;
    });
    EXPECT_GT(checked, 0);
  }
}

// Transformed normals agree with the triangle winding: for Box.gltf (a closed box under a
// rotation matrix) every triangle's geometric normal points the way its vertex normals do.
TEST(GltfSamples, BoxNormalsConsistentWithWinding) {
  const Scene scene = load_gltf(data_dir() + "Box_embedded/Box.gltf");
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Mesh& m = scene.meshes[0];
  ASSERT_EQ(m.triangles.size(), 12u);  // accessor 0: 36 indices
  for (const auto& t : m.triangles) {
    const glm::vec3 g = glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
    const glm::vec3 n = m.normals[t.x] + m.normals[t.y] + m.normals[t.z];
    EXPECT_GT(glm::dot(g, n), 0.0f);
    // The box is centred at the origin (accessor min/max +-0.5): outward normals point away.
    const glm::vec3 c = (m.positions[t.x] + m.positions[t.y] + m.positions[t.z]) / 3.0f;
    EXPECT_GT(glm::dot(n, c), 0.0f);
  }
  // Accessor 2 min/max are +-0.5; the root's matrix is a rotation, so bounds stay +-0.5.
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(scene.bounds.lo[a], -0.5, 1e-6);
    EXPECT_NEAR(scene.bounds.hi[a], 0.5, 1e-6);
  }
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_NEAR(scene.materials[0].base_color.r, 0.8f, 1e-6f);  // baseColorFactor in the file
  EXPECT_EQ(scene.materials[0].metallic, 1.0f);               // glTF default (absent)
  EXPECT_EQ(m.material, 0);
}

// The AssetGenerator planes have no NORMAL: generated normals on a flat mesh equal the unit
// normal of its first triangle, computed here from the raw buffer; all four variants agree.
TEST(GltfSamples, GeneratedNormalsOnFlatMesh) {
  for (const char* f : {"Mesh_PrimitiveMode_06.gltf", "Mesh_PrimitiveMode_13.gltf", "Mesh_PrimitiveMode_14.gltf",
                        "Mesh_PrimitiveMode_15.gltf"}) {
    SCOPED_TRACE(f);
    const std::string path = data_dir() + "AssetGenerator_PrimitiveMode_indices/" + f;
    const json doc = read_json(path);
    const auto buf = buffer0(path, doc);
    const auto p = vec3s(doc, buf, 0);
    std::array<std::size_t, 3> i0{0, 1, 2};
    if (doc["meshes"][0]["primitives"][0].contains("indices")) {
      const json& a = doc["accessors"][1];
      const json& v = doc["bufferViews"][a["bufferView"].get<int>()];
      const int ct = a["componentType"];
      const int cs = ct == 5121 ? 1 : ct == 5123 ? 2 : 4;
      for (int k = 0; k < 3; ++k) {
        std::uint32_t idx = 0;
        std::memcpy(&idx, &buf[v.value("byteOffset", 0) + a.value("byteOffset", 0) + k * cs], cs);
        i0[k] = idx;
      }
    }
    const glm::dvec3 a(p[i0[0]][0], p[i0[0]][1], p[i0[0]][2]), b(p[i0[1]][0], p[i0[1]][1], p[i0[1]][2]),
        c(p[i0[2]][0], p[i0[2]][1], p[i0[2]][2]);
    const glm::dvec3 expected = glm::normalize(glm::cross(b - a, c - a));
    EXPECT_NEAR(std::abs(expected.z), 1.0, 1e-9);  // the plane lies in z = 0 (accessor min/max)
    const Scene scene = load_gltf(path);
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.meshes[0].triangles.size(), 2u);
    for (const auto& n : scene.meshes[0].normals)
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(n[k], expected[k], 1e-6);
  }
}

TEST(GltfSamples, TexturedGlbDecodesTexture) {
  const std::string path = data_dir() + "BoxTextured_glb/BoxTextured.glb";
  const Scene scene = load_gltf(path);
  ASSERT_EQ(scene.textures.size(), 1u);
  // Width and height from the PNG IHDR chunk (big-endian at bytes 16..23 of the PNG stream,
  // which starts at bufferView 3's byteOffset inside the BIN chunk).
  const json doc = read_json(path);
  const auto bin = buffer0(path, doc);
  const std::size_t png = doc["bufferViews"][3]["byteOffset"];
  ASSERT_EQ(std::memcmp(&bin[png + 1], "PNG", 3), 0);
  auto be32 = [&](std::size_t o) {
    return (std::uint32_t(bin[o]) << 24) | (std::uint32_t(bin[o + 1]) << 16) | (std::uint32_t(bin[o + 2]) << 8) |
           bin[o + 3];
  };
  EXPECT_EQ(scene.textures[0].width, static_cast<int>(be32(png + 16)));
  EXPECT_EQ(scene.textures[0].height, static_cast<int>(be32(png + 20)));
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_EQ(scene.materials[0].base_color_texture, 0);
  EXPECT_EQ(scene.materials[0].metallic, 0.0f);   // metallicFactor 0.0 in the file
  EXPECT_EQ(scene.materials[0].roughness, 1.0f);  // default
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].uvs.size(), 24u);  // TEXCOORD_0 accessor count
  for (float v : scene.textures[0].rgba) ASSERT_TRUE(v >= 0.0f && v <= 1.0f);
}

// Cameras.gltf: node 1 holds the perspective camera (yfov 0.7, aspectRatio 1, znear 0.01,
// translation (0.5, 0.5, 3)); node 2's orthographic camera is ignored.
TEST(GltfSamples, PerspectiveCameraFromCamerasSample) {
  const Scene scene = load_gltf(data_dir() + "Cameras_embedded/Cameras.gltf");
  ASSERT_TRUE(scene.camera.has_value());
  EXPECT_DOUBLE_EQ(scene.camera->yfov, 0.7);
  EXPECT_DOUBLE_EQ(scene.camera->aspect_ratio, 1.0);
  EXPECT_DOUBLE_EQ(scene.camera->znear, 0.01);
  EXPECT_EQ(scene.camera->loc.pointer, "/nodes/1");
  const glm::dmat4& m = scene.camera->camera_to_world;
  const glm::dvec3 t(m[3]);
  EXPECT_NEAR(t.x, 0.5, 1e-12);
  EXPECT_NEAR(t.y, 0.5, 1e-12);
  EXPECT_NEAR(t.z, 3.0, 1e-12);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(m[c][r], c == r ? 1.0 : 0.0, 1e-12);
}

// Cubes.glb: its point light has no tof_emitter flag, so no emitter; KHR_lights_punctual is a
// required extension that the loader supports. DepthOfField's directional light is unflagged.
TEST(GltfSamples, UnflaggedLightsIgnored) {
  EXPECT_FALSE(load_gltf(data_dir() + "bevy_Cubes_lights_punctual/Cubes.glb").emitter.has_value());
  EXPECT_FALSE(load_gltf(data_dir() + "bevy_DepthOfFieldExample_glb/DepthOfFieldExample.glb").emitter.has_value());
}

// 15_transmission.gltf requires KHR_materials_transmission: parsed nominally and recorded.
TEST(GltfSamples, TransmissionRecordedNominally) {
  const std::string path = data_dir() + "BlenderIO_transmission_ior/15_transmission.gltf";
  const json doc = read_json(path);
  const Scene scene = load_gltf(path);
  std::size_t expected = 0, got = 0;
  for (const auto& m : doc["materials"])
    expected += m.contains("extensions") && m["extensions"].contains("KHR_materials_transmission");
  for (const auto& m : scene.materials)
    got += std::count(m.extensions.begin(), m.extensions.end(), "KHR_materials_transmission");
  EXPECT_GT(expected, 0u);
  EXPECT_EQ(got, expected);
}

// Blender's transmission / ior exports: every material's transmissionFactor and ior as read
// independently from the JSON (nlohmann), with the extension defaults (factor 0, ior 1.5).
TEST(GltfSamples, TransmissionAndIorParsed) {
  for (const char* f : {"15_transmission.gltf", "17_ior.gltf"}) {
    const std::string path = data_dir() + "BlenderIO_transmission_ior/" + f;
    const json doc = read_json(path);
    const Scene scene = load_gltf(path);
    ASSERT_EQ(scene.materials.size(), doc["materials"].size()) << f;
    int with = 0;
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
      const json& m = doc["materials"][i];
      const bool has = m.contains("extensions") && m["extensions"].contains("KHR_materials_transmission");
      ASSERT_EQ(scene.materials[i].transmission.has_value(), has) << f << " " << i;
      if (!has) continue;
      ++with;
      const json& t = m["extensions"]["KHR_materials_transmission"];
      EXPECT_FLOAT_EQ(scene.materials[i].transmission->factor, t.value("transmissionFactor", 0.0f));
      const float ior = m["extensions"].contains("KHR_materials_ior")
                            ? m["extensions"]["KHR_materials_ior"].value("ior", 1.5f)
                            : 1.5f;
      EXPECT_FLOAT_EQ(scene.materials[i].transmission->ior, ior) << f << " " << i;
      EXPECT_TRUE(scene.materials[i].transmission->thin_walled);
    }
    EXPECT_GT(with, 0) << f;
  }
}

}  // namespace
}  // namespace tof::scene::test
