// KHR_materials_transmission / _ior / _volume / _diffuse_transmission parsed into
// Material::transmission and Material::diffuse_transmission. Expected values are the glTF
// extension specs' definitions and defaults (KHR_materials_ior: ior default 1.5, >= 1;
// KHR_materials_volume: thicknessFactor 0 = thin-walled, attenuationDistance default +inf;
// KHR_materials_diffuse_transmission: factor default 0, colour default [1, 1, 1]).
#include <cmath>
#include <limits>

#include "gltf_builder.h"

namespace tof::scene::test {
namespace {

// One triangle with material 0 = `mat`.
std::string one_material(const TempDir& dir, const json& mat, const std::string& name = "m") {
  GltfBuilder b;
  const int pos = b.vec3(unit_triangle());
  const int mesh = b.mesh(pos, -1, -1, 0);
  b.node({{"mesh", mesh}});
  b.doc["materials"] = json::array({mat});
  return b.write(dir, name);
}

json with_ext(json ext) { return json{{"name", "sheet"}, {"extensions", std::move(ext)}}; }

TEST(GltfMaterials, NoExtensionsNoSubStructs) {
  TempDir dir;
  const Scene s = load_gltf(one_material(dir, json{{"name", "plain"}}));
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_FALSE(s.materials[0].transmission.has_value());
  EXPECT_FALSE(s.materials[0].diffuse_transmission.has_value());
}

TEST(GltfMaterials, TransmissionDefaultsThinWalled) {
  TempDir dir;
  const Scene s = load_gltf(one_material(dir, with_ext({{"KHR_materials_transmission", json::object()}})));
  const Material& m = s.materials[0];
  ASSERT_TRUE(m.transmission.has_value());
  EXPECT_EQ(m.transmission->factor, 0.0f);   // spec default transmissionFactor 0
  EXPECT_EQ(m.transmission->ior, 1.5f);      // KHR_materials_ior default
  EXPECT_TRUE(m.transmission->thin_walled);  // no KHR_materials_volume
  EXPECT_TRUE(std::isinf(m.transmission->attenuation_distance));
}

TEST(GltfMaterials, TransmissionIorVolume) {
  TempDir dir;
  const Scene s = load_gltf(one_material(
      dir,
      with_ext({{"KHR_materials_transmission", {{"transmissionFactor", 0.8}}},
                {"KHR_materials_ior", {{"ior", 1.33}}},
                {"KHR_materials_volume",
                 {{"thicknessFactor", 0.01}, {"attenuationDistance", 0.5}, {"attenuationColor", {0.9, 0.8, 0.7}}}}})));
  const Material& m = s.materials[0];
  ASSERT_TRUE(m.transmission.has_value());
  const Transmission& t = *m.transmission;
  EXPECT_FLOAT_EQ(t.factor, 0.8f);
  EXPECT_FLOAT_EQ(t.ior, 1.33f);
  EXPECT_FALSE(t.thin_walled);
  EXPECT_FLOAT_EQ(t.thickness, 0.01f);
  EXPECT_FLOAT_EQ(t.attenuation_distance, 0.5f);
  EXPECT_FLOAT_EQ(t.attenuation_color.x, 0.9f);
  EXPECT_FLOAT_EQ(t.attenuation_color.y, 0.8f);
  EXPECT_FLOAT_EQ(t.attenuation_color.z, 0.7f);
  EXPECT_EQ(m.extensions.size(), 3u);
}

TEST(GltfMaterials, VolumeWithZeroThicknessIsThinWalled) {
  TempDir dir;
  const Scene s = load_gltf(one_material(dir, with_ext({{"KHR_materials_transmission", {{"transmissionFactor", 1.0}}},
                                                        {"KHR_materials_volume", {{"thicknessFactor", 0.0}}}})));
  EXPECT_TRUE(s.materials[0].transmission->thin_walled);
}

TEST(GltfMaterials, DiffuseTransmission) {
  TempDir dir;
  const Scene s = load_gltf(one_material(
      dir, with_ext({{"KHR_materials_diffuse_transmission",
                      {{"diffuseTransmissionFactor", 0.25}, {"diffuseTransmissionColorFactor", {1.0, 0.5, 0.0}}}}})));
  const Material& m = s.materials[0];
  ASSERT_TRUE(m.diffuse_transmission.has_value());
  EXPECT_FALSE(m.transmission.has_value());
  EXPECT_FLOAT_EQ(m.diffuse_transmission->factor, 0.25f);
  EXPECT_FLOAT_EQ(m.diffuse_transmission->color.y, 0.5f);
  EXPECT_FLOAT_EQ(m.diffuse_transmission->color.z, 0.0f);
}

TEST(GltfMaterials, TexturesAndUnknownKeysWarned) {
  TempDir dir;
  const Scene s = load_gltf(one_material(
      dir, with_ext({{"KHR_materials_transmission",
                      {{"transmissionFactor", 0.5}, {"transmissionTexture", {{"index", 0}}}, {"bogus", 1}}}})));
  int tex = 0, unknown = 0;
  for (const std::string& w : s.warnings) {
    if (w.find("/materials/0/extensions/KHR_materials_transmission/transmissionTexture: texture ignored") !=
        std::string::npos)
      ++tex;
    if (w.find("/materials/0/extensions/KHR_materials_transmission/bogus: unknown key") != std::string::npos) ++unknown;
  }
  EXPECT_EQ(tex, 1);
  EXPECT_EQ(unknown, 1);
}

TEST(GltfMaterials, BadValuesNamePointer) {
  TempDir dir;
  expect_error(
      one_material(
          dir, with_ext({{"KHR_materials_transmission", json::object()}, {"KHR_materials_ior", {{"ior", 0.5}}}}), "a"),
      "/materials/0/extensions/KHR_materials_ior/ior", "expected a number in [1, 10], got 0.5");
  expect_error(one_material(dir, with_ext({{"KHR_materials_transmission", {{"transmissionFactor", 1.5}}}}), "b"),
               "/materials/0/extensions/KHR_materials_transmission/transmissionFactor",
               "expected a number in [0, 1], got 1.5");
  expect_error(one_material(dir, with_ext({{"KHR_materials_transmission", {{"transmissionFactor", "x"}}}}), "c"),
               "/materials/0/extensions/KHR_materials_transmission/transmissionFactor", "expected a number");
  expect_error(one_material(dir,
                            with_ext({{"KHR_materials_transmission", json::object()},
                                      {"KHR_materials_volume", {{"thicknessFactor", -1}}}}),
                            "d"),
               "/materials/0/extensions/KHR_materials_volume/thicknessFactor", "expected a number >= 0, got -1");
  expect_error(one_material(dir,
                            with_ext({{"KHR_materials_transmission", json::object()},
                                      {"KHR_materials_volume", {{"attenuationDistance", 0}}}}),
                            "e"),
               "/materials/0/extensions/KHR_materials_volume/attenuationDistance",
               "expected a number >= 1e-09 (metres), got 0");
  expect_error(one_material(dir,
                            with_ext({{"KHR_materials_transmission", json::object()},
                                      {"KHR_materials_volume", {{"attenuationColor", {1, 2, 1}}}}}),
                            "f"),
               "/materials/0/extensions/KHR_materials_volume/attenuationColor/1", "expected a number in [0, 1], got 2");
  expect_error(
      one_material(
          dir, with_ext({{"KHR_materials_diffuse_transmission", {{"diffuseTransmissionColorFactor", {1, 1}}}}}), "g"),
      "/materials/0/extensions/KHR_materials_diffuse_transmission/diffuseTransmissionColorFactor",
      "expected an array of 3 numbers");
}

// Project extensions (docs/materials.md): values, defaults, pointer-named errors, unknown keys.
TEST(GltfMaterials, ProjectFluorescenceAndSubsurface) {
  TempDir dir;
  const Scene s = load_gltf(
      one_material(dir, with_ext({{"TOF_materials_fluorescence", {{"lifetime_s", 32e-9}, {"quantum_yield", 0.5}}},
                                  {"TOF_materials_subsurface",
                                   {{"sigma_s_per_m", 120.0}, {"sigma_a_per_m", 0.5}, {"g", 0.8}, {"colour", 1}}},
                                  {"KHR_materials_ior", {{"ior", 1.4}}}})));
  const Material& m = s.materials[0];
  ASSERT_TRUE(m.fluorescence.has_value());
  EXPECT_DOUBLE_EQ(m.fluorescence->lifetime_s, 32e-9);
  EXPECT_DOUBLE_EQ(m.fluorescence->quantum_yield, 0.5);
  ASSERT_TRUE(m.subsurface.has_value());
  EXPECT_DOUBLE_EQ(m.subsurface->sigma_s_per_m, 120.0);
  EXPECT_DOUBLE_EQ(m.subsurface->sigma_a_per_m, 0.5);
  EXPECT_DOUBLE_EQ(m.subsurface->g, 0.8);
  EXPECT_FLOAT_EQ(m.ior, 1.4f);  // interface index of the medium
  EXPECT_FALSE(m.transmission.has_value());
  int unknown = 0;
  for (const std::string& w : s.warnings)
    if (w.find("/materials/0/extensions/TOF_materials_subsurface/colour: unknown key ignored") != std::string::npos)
      ++unknown;
  EXPECT_EQ(unknown, 1);
  // Defaults: quantum_yield 1; sigma_s = sigma_a = g = 0; ior 1.5.
  const Scene d = load_gltf(one_material(
      dir,
      with_ext({{"TOF_materials_fluorescence", {{"lifetime_s", 1e-9}}}, {"TOF_materials_subsurface", json::object()}}),
      "defaults"));
  EXPECT_DOUBLE_EQ(d.materials[0].fluorescence->quantum_yield, 1.0);
  EXPECT_DOUBLE_EQ(d.materials[0].subsurface->sigma_s_per_m, 0.0);
  EXPECT_DOUBLE_EQ(d.materials[0].subsurface->g, 0.0);
  EXPECT_FLOAT_EQ(d.materials[0].ior, 1.5f);
  // Without the extensions: no sub-structs.
  const Scene p = load_gltf(one_material(dir, json{{"name", "plain"}}, "plain"));
  EXPECT_FALSE(p.materials[0].fluorescence.has_value());
  EXPECT_FALSE(p.materials[0].subsurface.has_value());
}

TEST(GltfMaterials, ProjectExtensionsRequiredAccepted) {
  TempDir dir;
  GltfBuilder b;
  const int pos = b.vec3(unit_triangle());
  const int mesh = b.mesh(pos, -1, -1, 0);
  b.node({{"mesh", mesh}});
  b.doc["materials"] = json::array({with_ext({{"TOF_materials_fluorescence", {{"lifetime_s", 1e-8}}}})});
  b.doc["extensionsUsed"] = {"TOF_materials_fluorescence", "TOF_materials_subsurface"};
  b.doc["extensionsRequired"] = {"TOF_materials_fluorescence", "TOF_materials_subsurface"};
  const Scene s = load_gltf(b.write(dir, "req"));
  ASSERT_TRUE(s.materials[0].fluorescence.has_value());
  ASSERT_EQ(s.materials[0].extensions.size(), 1u);
  EXPECT_EQ(s.materials[0].extensions[0], "TOF_materials_fluorescence");
}

TEST(GltfMaterials, ProjectExtensionBadValuesNamePointer) {
  TempDir dir;
  expect_error(one_material(dir, with_ext({{"TOF_materials_subsurface", {{"g", 1.5}}}}), "a"),
               "/materials/0/extensions/TOF_materials_subsurface/g", "expected a number in (-1, 1), got 1.5");
  expect_error(one_material(dir, with_ext({{"TOF_materials_subsurface", {{"sigma_s_per_m", -2}}}}), "b"),
               "/materials/0/extensions/TOF_materials_subsurface/sigma_s_per_m",
               "expected 0 or a number in [1e-06, 1e+09] (1/m), got -2");
  expect_error(one_material(dir, with_ext({{"TOF_materials_subsurface", {{"sigma_a_per_m", "x"}}}}), "c"),
               "/materials/0/extensions/TOF_materials_subsurface/sigma_a_per_m", "expected 0 or a number");
  expect_error(one_material(dir, with_ext({{"TOF_materials_fluorescence", {{"lifetime_s", 0}}}}), "d"),
               "/materials/0/extensions/TOF_materials_fluorescence/lifetime_s",
               "expected a number in [1e-15, 1] (seconds), got 0");
  expect_error(one_material(dir, with_ext({{"TOF_materials_fluorescence", {{"quantum_yield", 0.5}}}}), "e"),
               "/materials/0/extensions/TOF_materials_fluorescence/lifetime_s", "missing");
  expect_error(
      one_material(dir, with_ext({{"TOF_materials_fluorescence", {{"lifetime_s", 1e-9}, {"quantum_yield", 1.5}}}}),
                   "f"),
      "/materials/0/extensions/TOF_materials_fluorescence/quantum_yield", "expected a number in (0, 1], got 1.5");
}

}  // namespace
}  // namespace tof::scene::test
