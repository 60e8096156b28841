// The loader on small glTF files written by the test (gltf_builder.h), whose correct result
// follows analytically from the glTF 2.0 spec: transforms, winding, normals, index types,
// strips/fans, sparse accessors, textures, camera, emitter, scene selection.
#include <cmath>

#include "gltf_builder.h"

namespace tof::scene::test {
namespace {

constexpr double kS45 = 0.70710678118654752440;  // sin(45 deg) = cos(45 deg)

void expect_vec(const glm::vec3& a, const glm::dvec3& e, double tol = 1e-6) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], e[k], tol) << "component " << k;
}

// Parent: T = (1,2,3), R = 90 deg about +Z; child: S = 2. (x, y) -> (-y, x) under R.
// Vertices (0,0,0), (1,0,0), (0,1,0) -> scaled (0,0,0), (2,0,0), (0,2,0) -> rotated (0,0,0),
// (0,2,0), (-2,0,0) -> translated (1,2,3), (1,4,3), (-1,2,3).
TEST(GltfInline, TrsHierarchyWorldPositions) {
  TempDir dir;
  GltfBuilder b;
  const int mesh = b.mesh(b.vec3(unit_triangle()));
  const int child = b.node({{"scale", {2, 2, 2}}, {"mesh", mesh}}, false);
  b.node({{"translation", {1, 2, 3}}, {"rotation", {0, 0, kS45, kS45}}, {"children", {child}}});
  const Scene s = load_gltf(b.write(dir, "trs"));
  ASSERT_EQ(s.meshes.size(), 1u);
  const Mesh& m = s.meshes[0];
  expect_vec(m.positions[0], {1, 2, 3});
  expect_vec(m.positions[1], {1, 4, 3});
  expect_vec(m.positions[2], {-1, 2, 3});
  expect_vec(m.normals[0], {0, 0, 1});  // rotation about Z keeps the +Z normal
  EXPECT_EQ(m.object_id, child);
  EXPECT_EQ(m.loc.pointer, "/meshes/0/primitives/0");
  EXPECT_EQ(m.material, -1);  // no material: the glTF default material
  EXPECT_NEAR(s.bounds.lo.x, -1, 1e-6);
  EXPECT_NEAR(s.bounds.hi.y, 4, 1e-6);
  EXPECT_NEAR(s.bounds.lo.z, 3, 1e-6);
}

// A column-major `matrix` parent (translation (0,0,5) in elements 12..14) over a TRS child.
TEST(GltfInline, MatrixParentComposesWithTrsChild) {
  TempDir dir;
  GltfBuilder b;
  const int mesh = b.mesh(b.vec3(unit_triangle()));
  const int child = b.node({{"translation", {1, 0, 0}}, {"mesh", mesh}}, false);
  b.node({{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1}}, {"children", {child}}});
  const Scene s = load_gltf(b.write(dir, "matrix"));
  expect_vec(s.meshes[0].positions[0], {1, 0, 5});
  expect_vec(s.meshes[0].positions[2], {1, 1, 5});
}

// Mirror S = (-1, 1, 1): positions (0,0,0), (-1,0,0), (0,1,0); file winding would now face -Z,
// the inverse-transpose of diag(-1,1,1) keeps the normal (0,0,1), so the loader must reverse the
// winding to (0, 2, 1) for the geometric normal to stay +Z.
TEST(GltfInline, NegativeDeterminantFlipsWinding) {
  TempDir dir;
  GltfBuilder b;
  const int n = b.vec3({{0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
  const int mesh = b.mesh(b.vec3(unit_triangle()), -1, n);
  b.node({{"scale", {-1, 1, 1}}, {"mesh", mesh}});
  const Scene s = load_gltf(b.write(dir, "mirror"));
  const Mesh& m = s.meshes[0];
  EXPECT_EQ(m.triangles[0], glm::uvec3(0, 2, 1));
  expect_vec(m.normals[0], {0, 0, 1});
  const glm::vec3 g = glm::cross(m.positions[m.triangles[0].y] - m.positions[m.triangles[0].x],
                                 m.positions[m.triangles[0].z] - m.positions[m.triangles[0].x]);
  EXPECT_GT(g.z, 0.0f);
}

// Normals transform by the inverse transpose: the plane x + y = 1 (normal (1,1,0)/sqrt2) scaled
// by (1, 2, 1) becomes x + y/2 = 1, normal (2, 1, 0)/sqrt5.
TEST(GltfInline, NonUniformScaleNormalsInverseTranspose) {
  TempDir dir;
  GltfBuilder b;
  const float r = static_cast<float>(kS45);
  const int n = b.vec3({{r, r, 0}, {r, r, 0}, {r, r, 0}});
  const int mesh = b.mesh(b.vec3({{1, 0, 0}, {0, 1, 0}, {1, 0, 1}}), -1, n);
  b.node({{"scale", {1, 2, 1}}, {"mesh", mesh}});
  const Scene s = load_gltf(b.write(dir, "aniso"));
  for (const auto& v : s.meshes[0].normals) expect_vec(v, glm::dvec3(2, 1, 0) / std::sqrt(5.0));
}

// Area weighting: triangle A = (0,0,0), (2,0,0), (0,1,0) has (b-a)x(c-a) = (0,0,2); triangle
// B = (0,0,0), (0,1,0), (0,0,1) has (1,0,0). Shared vertex 0: normalize(1, 0, 2).
TEST(GltfInline, GeneratedNormalsAreAreaWeighted) {
  TempDir dir;
  GltfBuilder b;
  const int pos = b.vec3({{0, 0, 0}, {2, 0, 0}, {0, 1, 0}, {0, 1, 0}, {0, 0, 1}});
  const int mesh = b.mesh(pos, b.indices(std::vector<std::uint16_t>{0, 1, 2, 0, 3, 4}));
  b.node({{"mesh", mesh}});
  const Scene s = load_gltf(b.write(dir, "area"));
  const Mesh& m = s.meshes[0];
  expect_vec(m.normals[0], glm::dvec3(1, 0, 2) / std::sqrt(5.0));
  expect_vec(m.normals[1], {0, 0, 1});
  expect_vec(m.normals[2], {0, 0, 1});
  expect_vec(m.normals[3], {1, 0, 0});
  expect_vec(m.normals[4], {1, 0, 0});
}

// The same two triangles through uint8, uint16, uint32 and no index accessor.
TEST(GltfInline, IndexComponentTypes) {
  TempDir dir;
  GltfBuilder b;
  const std::vector<glm::vec3> quad = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const int pos = b.vec3(quad);
  const int m8 = b.mesh(pos, b.indices(std::vector<std::uint8_t>{0, 1, 2, 0, 2, 3}));
  const int m16 = b.mesh(pos, b.indices(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 3}));
  const int m32 = b.mesh(pos, b.indices(std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
  const int flat = b.mesh(b.vec3({quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]}));
  for (int m : {m8, m16, m32, flat}) b.node({{"mesh", m}});
  const Scene s = load_gltf(b.write(dir, "idx"));
  ASSERT_EQ(s.meshes.size(), 4u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(s.meshes[k].triangles, (std::vector<glm::uvec3>{{0, 1, 2}, {0, 2, 3}}));
    EXPECT_EQ(s.meshes[k].object_id, k);
  }
  EXPECT_EQ(s.meshes[3].triangles, (std::vector<glm::uvec3>{{0, 1, 2}, {3, 4, 5}}));
}

// glTF 2.0 sec. 3.7.2.1: strip triangle i = (v_i, v_{i+1+i%2}, v_{i+2-i%2}); fan triangle
// i = (v_{i+1}, v_{i+2}, v_0).
TEST(GltfInline, StripsAndFansTriangulated) {
  TempDir dir;
  GltfBuilder b;
  const int pos = b.vec3({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}});
  b.node({{"mesh", b.mesh(pos, -1, -1, -1, 5)}});
  b.node({{"mesh", b.mesh(pos, -1, -1, -1, 6)}});
  const Scene s = load_gltf(b.write(dir, "strip"));
  ASSERT_EQ(s.meshes.size(), 2u);
  EXPECT_EQ(s.meshes[0].triangles, (std::vector<glm::uvec3>{{0, 1, 2}, {1, 3, 2}}));
  EXPECT_EQ(s.meshes[1].triangles, (std::vector<glm::uvec3>{{1, 2, 0}, {2, 3, 0}}));
}

// Sparse accessor (sec. 3.6.2.3): element 1 of the base positions replaced by (5, 0, 0).
TEST(GltfInline, SparseAccessorSubstitutes) {
  TempDir dir;
  GltfBuilder b;
  const int pos = b.vec3(unit_triangle());
  const std::vector<std::uint16_t> si = {1, 0};  // one index (padded to 4 bytes)
  const std::vector<glm::vec3> sv = {{5, 0, 0}};
  const int iv = b.view(si.data(), 4);
  const int vv = b.view(sv.data(), 12);
  b.doc["accessors"][pos]["sparse"] = {
      {"count", 1}, {"indices", {{"bufferView", iv}, {"componentType", 5123}}}, {"values", {{"bufferView", vv}}}};
  b.node({{"mesh", b.mesh(pos)}});
  const Scene s = load_gltf(b.write(dir, "sparse"));
  expect_vec(s.meshes[0].positions[0], {0, 0, 0});
  expect_vec(s.meshes[0].positions[1], {5, 0, 0});
  expect_vec(s.meshes[0].positions[2], {0, 1, 0});
}

// A 2x2 24-bit BMP (rows stored bottom-up, BGR, rows padded to 4 bytes). Image rows top to
// bottom: (188,64,0) (255,128,32) / (0,0,0) (10,20,30).
std::vector<unsigned char> bmp_2x2() {
  std::vector<unsigned char> f(70, 0);
  auto put32 = [&](std::size_t o, std::uint32_t v) { std::memcpy(&f[o], &v, 4); };
  f[0] = 'B';
  f[1] = 'M';
  put32(2, 70);
  put32(10, 54);
  put32(14, 40);
  put32(18, 2);
  put32(22, 2);
  f[26] = 1;   // planes
  f[28] = 24;  // bits per pixel
  put32(34, 16);
  const unsigned char bottom[8] = {0, 0, 0, 30, 20, 10, 0, 0};
  const unsigned char top[8] = {0, 64, 188, 32, 128, 255, 0, 0};
  std::memcpy(&f[54], bottom, 8);
  std::memcpy(&f[62], top, 8);
  return f;
}

// sRGB EOTF, IEC 61966-2-1.
double srgb_to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

TEST(GltfInline, TextureTexelsDecoded) {
  TempDir dir;
  write_bytes(dir.file("tex.bmp"), bmp_2x2());
  GltfBuilder b;
  const int uv = b.vec2({{0, 0}, {1, 0}, {0, 1}});
  b.doc["images"] = json::array({json{{"uri", "tex.bmp"}}});
  b.doc["textures"] = json::array({json{{"source", 0}}});
  b.doc["materials"] = json::array({json{{"pbrMetallicRoughness",
                                          {{"baseColorTexture", {{"index", 0}}},
                                           {"metallicRoughnessTexture", {{"index", 0}}},
                                           {"baseColorFactor", {0.5, 0.5, 0.5, 1}},
                                           {"metallicFactor", 0.25},
                                           {"roughnessFactor", 0.4}}},
                                         {"doubleSided", true}}});
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()), -1, -1, 0, -1, uv)}});
  const Scene s = load_gltf(b.write(dir, "tex"));
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_FLOAT_EQ(m.base_color.r, 0.5f);
  EXPECT_FLOAT_EQ(m.metallic, 0.25f);
  EXPECT_FLOAT_EQ(m.roughness, 0.4f);
  EXPECT_TRUE(m.double_sided);
  ASSERT_GE(m.base_color_texture, 0);
  ASSERT_GE(m.metallic_roughness_texture, 0);
  EXPECT_NE(m.base_color_texture, m.metallic_roughness_texture);  // sRGB vs linear decode
  const Texture& bc = s.textures[static_cast<std::size_t>(m.base_color_texture)];
  const Texture& mr = s.textures[static_cast<std::size_t>(m.metallic_roughness_texture)];
  ASSERT_EQ(bc.width, 2);
  ASSERT_EQ(bc.height, 2);
  // Texel centres: uv (0.25, 0.25) = top-left, (0.75, 0.25) = top-right, (0.75, 0.75) = bottom-right.
  const glm::vec4 tl = bc.sample({0.25f, 0.25f});
  EXPECT_NEAR(tl.r, srgb_to_linear(188 / 255.0), 1e-6);
  EXPECT_NEAR(tl.g, srgb_to_linear(64 / 255.0), 1e-6);
  EXPECT_NEAR(tl.b, 0.0, 1e-6);
  EXPECT_NEAR(tl.a, 1.0, 1e-6);
  const glm::vec4 tr = bc.sample({0.75f, 0.25f});
  EXPECT_NEAR(tr.r, 1.0, 1e-6);
  EXPECT_NEAR(tr.b, srgb_to_linear(32 / 255.0), 1e-6);
  const glm::vec4 br = mr.sample({0.75f, 0.75f});  // linear data: value / 255
  EXPECT_NEAR(br.r, 10 / 255.0, 1e-6);
  EXPECT_NEAR(br.g, 20 / 255.0, 1e-6);
  EXPECT_NEAR(br.b, 30 / 255.0, 1e-6);
  EXPECT_EQ(s.meshes[0].uvs.size(), 3u);
  EXPECT_FLOAT_EQ(s.meshes[0].uvs[2].y, 1.0f);
}

// First perspective camera in traversal order; scale removed from camera_to_world. Node:
// T = (1,2,3), R = 90 deg about +Y (x -> -z, z -> x), S = 3. Camera axes in world: x = (0,0,-1),
// y = (0,1,0), z = (1,0,0), so it looks along -z_cam = (-1,0,0).
TEST(GltfInline, CameraFirstPerspectiveScaleRemoved) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["cameras"] = json::array(
      {json{{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 10}}}},
       json{{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"aspectRatio", 1.5}, {"znear", 0.1}}}},
       json{{"type", "perspective"}, {"perspective", {{"yfov", 0.9}, {"znear", 0.2}}}}});
  b.node({{"camera", 0}});
  const int cam =
      b.node({{"camera", 1}, {"translation", {1, 2, 3}}, {"rotation", {0, kS45, 0, kS45}}, {"scale", {3, 3, 3}}});
  b.node({{"camera", 2}});
  const Scene s = load_gltf(b.write(dir, "cam"));
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.camera->loc.pointer, "/nodes/" + std::to_string(cam));
  EXPECT_DOUBLE_EQ(s.camera->yfov, 0.5);
  EXPECT_DOUBLE_EQ(s.camera->aspect_ratio, 1.5);
  EXPECT_DOUBLE_EQ(s.camera->znear, 0.1);
  const glm::dmat4& m = s.camera->camera_to_world;
  const glm::dvec3 ex[4] = {{0, 0, -1}, {0, 1, 0}, {1, 0, 0}, {1, 2, 3}};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(m[c][r], ex[c][r], 1e-12) << "column " << c;
  EXPECT_NEAR(m[3][3], 1.0, 1e-15);
}

json lights_ext(json lights) { return {{"KHR_lights_punctual", {{"lights", std::move(lights)}}}}; }

// Spot light flagged in the light's extras, on a node at (0,1,0) rotated -90 deg about +X:
// R_x(-90) maps local -Z to (0,-1,0).
TEST(GltfInline, SpotEmitterFromLightExtras) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc["extensions"] = lights_ext(json::array({json{{"type", "point"}, {"intensity", 9}},  // unflagged: ignored
                                                json{{"type", "spot"},
                                                     {"intensity", 5},
                                                     {"color", {1, 0.5, 0.25}},
                                                     {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}}},
                                                     {"extras", {{"tof_emitter", true}}}}}));
  b.node({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  const int ln = b.node({{"translation", {0, 1, 0}},
                         {"rotation", {-kS45, 0, 0, kS45}},
                         {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  const Scene s = load_gltf(b.write(dir, "spot"));
  ASSERT_TRUE(s.emitter.has_value());
  const Emitter& e = *s.emitter;
  EXPECT_EQ(e.type, Emitter::Type::Spot);
  EXPECT_EQ(e.profile, Emitter::Profile::KhrSpot);
  EXPECT_EQ(e.loc.pointer, "/nodes/" + std::to_string(ln));
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(e.position[k], glm::dvec3(0, 1, 0)[k], 1e-12);
    EXPECT_NEAR(e.direction[k], glm::dvec3(0, -1, 0)[k], 1e-12);
    EXPECT_DOUBLE_EQ(e.color[k], glm::dvec3(1, 0.5, 0.25)[k]);
  }
  EXPECT_DOUBLE_EQ(e.intensity, 5.0);
  EXPECT_DOUBLE_EQ(e.inner_cone, 0.2);
  EXPECT_DOUBLE_EQ(e.outer_cone, 0.6);
}

TEST(GltfInline, PointEmitterFromNodeExtrasAndUnflaggedIgnored) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["extensions"] = lights_ext(json::array({json{{"type", "point"}, {"intensity", 2.5}}}));
  b.node({{"translation", {0, 0, 4}},
          {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}},
          {"extras", {{"tof_emitter", true}}}});
  const std::string flagged = b.write(dir, "point");
  const Scene s = load_gltf(flagged);
  ASSERT_TRUE(s.emitter.has_value());
  EXPECT_EQ(s.emitter->type, Emitter::Type::Point);
  EXPECT_DOUBLE_EQ(s.emitter->position.z, 4.0);
  EXPECT_DOUBLE_EQ(s.emitter->intensity, 2.5);
  b.doc["nodes"][1]["extras"]["tof_emitter"] = false;
  EXPECT_FALSE(load_gltf(b.write(dir, "unflagged")).emitter.has_value());
}

TEST(GltfInline, DirectionalEmitterIsAnError) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["extensions"] = lights_ext(json::array({json{{"type", "directional"}, {"extras", {{"tof_emitter", true}}}}}));
  b.node({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  expect_error(b.write(dir, "dir"), "/extensions/KHR_lights_punctual/lights/0", "directional");
}

// `scene` selects the scene; without it scene 0; without scenes all root nodes.
TEST(GltfInline, DefaultSceneSelection) {
  TempDir dir;
  GltfBuilder b;
  const int m0 = b.mesh(b.vec3(unit_triangle()));
  const int n0 = b.node({{"mesh", m0}});
  const int n1 = b.node({{"mesh", m0}, {"translation", {0, 0, 1}}}, false);
  b.doc["scenes"].push_back({{"nodes", {n1}}});
  b.doc["scene"] = 1;
  Scene s = load_gltf(b.write(dir, "s1"));
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].object_id, n1);
  b.doc.erase("scene");
  s = load_gltf(b.write(dir, "s0"));
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].object_id, n0);
  b.doc.erase("scenes");
  const int parent = b.node({{"children", {n1}}}, false);  // n1 becomes a child: not a root
  (void)parent;
  s = load_gltf(b.write(dir, "none"));
  EXPECT_EQ(s.meshes.size(), 2u);  // n0 (root) and n1 once, under the new root
}

}  // namespace
}  // namespace tof::scene::test
