// Broken copies of real sample files, made at run time in a temp folder: each must give a
// SceneError whose what() is "file: /json/pointer: message" (the pointer of the broken part,
// by the glTF 2.0 spec's structure). Plus a corruption loop that may only ever produce a valid
// scene or a SceneError (run it under -DTOF_SANITIZE=ON too).
#include <cmath>
#include <limits>

#include "gltf_builder.h"

namespace tof::scene::test {
namespace {

const std::string kPlane = "AssetGenerator_PrimitiveMode_indices/Mesh_PrimitiveMode_13.gltf";  // uint32 indices

// Copies the sample's .gltf (edited by `edit`) and, unless `copy_bin` is false, its .bin.
std::string broken_copy(const TempDir& dir, const std::function<void(json&)>& edit, bool copy_bin = true,
                        std::vector<unsigned char>* bin_override = nullptr) {
  const std::string src = data_dir() + kPlane;
  json doc = read_json(src);
  edit(doc);
  const std::string bin_name = doc["buffers"][0]["uri"];
  if (copy_bin) {
    auto bin = bin_override ? *bin_override : read_bytes((fs::path(src).parent_path() / bin_name).string());
    write_bytes(dir.file(bin_name), bin);
  }
  write_text(dir.file("broken.gltf"), doc.dump());
  return dir.file("broken.gltf");
}

std::vector<unsigned char> plane_bin() {
  return read_bytes(data_dir() + "AssetGenerator_PrimitiveMode_indices/Mesh_PrimitiveMode_13.bin");
}

TEST(GltfErrors, UnbrokenCopyLoads) {
  TempDir dir;
  const std::string p = broken_copy(dir, [](json&) {});
  EXPECT_EQ(load_gltf(p).meshes.size(), 1u);
}

TEST(GltfErrors, MissingBufferFile) {
  TempDir dir;
  expect_error(broken_copy(
                   dir, [](json&) {}, false),
               "/buffers/0", "not found");
}

TEST(GltfErrors, TruncatedBuffer) {
  TempDir dir;
  auto bin = plane_bin();
  bin.resize(bin.size() - 8);
  expect_error(broken_copy(
                   dir, [](json&) {}, true, &bin),
               "/buffers/0", "short buffer");
}

TEST(GltfErrors, BufferLongerThanByteLength) {
  TempDir dir;
  auto bin = plane_bin();
  bin.resize(bin.size() + 16, 0);
  expect_error(broken_copy(
                   dir, [](json&) {}, true, &bin),
               "/buffers/0", "byteLength");
}

TEST(GltfErrors, AccessorOutOfRange) {
  TempDir dir;
  // Accessor 0 (POSITION, VEC3 float) reads 12 bytes more than its bufferView holds.
  expect_error(
      broken_copy(dir, [](json& d) { d["accessors"][0]["count"] = d["accessors"][0]["count"].get<int>() + 1; }),
      "/accessors/0", "byteLength");
  expect_error(broken_copy(dir, [](json& d) { d["accessors"][0]["byteOffset"] = 4; }), "/accessors/0");
}

TEST(GltfErrors, BufferViewOutsideBuffer) {
  TempDir dir;
  expect_error(broken_copy(dir, [](json& d) { d["bufferViews"][1]["byteOffset"] = 1 << 20; }), "/bufferViews/1",
               "exceeds buffer");
  expect_error(broken_copy(dir, [](json& d) { d["bufferViews"][0]["buffer"] = 3; }), "/bufferViews/0/buffer");
}

// Index accessor (accessor 1, uint32) element 2 set to 99 while POSITION has 4 vertices.
TEST(GltfErrors, IndexOutOfRange) {
  TempDir dir;
  const json doc = read_json(data_dir() + kPlane);
  auto bin = plane_bin();
  const std::size_t off = doc["bufferViews"][doc["accessors"][1]["bufferView"].get<int>()].value("byteOffset", 0) +
                          doc["accessors"][1].value("byteOffset", 0) + 2 * 4;
  const std::uint32_t bad = 99;
  std::memcpy(&bin[off], &bad, 4);
  expect_error(broken_copy(
                   dir, [](json&) {}, true, &bin),
               "/accessors/1", "index 99");
}

TEST(GltfErrors, NanPosition) {
  TempDir dir;
  const json doc = read_json(data_dir() + kPlane);
  auto bin = plane_bin();
  const std::size_t off = doc["bufferViews"][doc["accessors"][0]["bufferView"].get<int>()].value("byteOffset", 0) + 4;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&bin[off], &nan, 4);
  expect_error(broken_copy(
                   dir, [](json&) {}, true, &bin),
               "/accessors/0", "non-finite");
  const float inf = std::numeric_limits<float>::infinity();
  std::memcpy(&bin[off], &inf, 4);
  expect_error(broken_copy(
                   dir, [](json&) {}, true, &bin),
               "/accessors/0", "non-finite");
}

TEST(GltfErrors, UnsupportedRequiredExtension) {
  TempDir dir;
  expect_error(broken_copy(dir,
                           [](json& d) {
                             d["extensionsUsed"] = {"KHR_lights_punctual", "KHR_texture_transform"};
                             d["extensionsRequired"] = {"KHR_lights_punctual", "KHR_texture_transform"};
                           }),
               "/extensionsRequired/1", "KHR_texture_transform");
  expect_error(broken_copy(dir, [](json& d) { d["extensionsRequired"] = {"KHR_draco_mesh_compression"}; }),
               "/extensionsRequired/0", "KHR_draco_mesh_compression");
}

TEST(GltfErrors, NonTriangleMode) {
  TempDir dir;
  for (int mode : {0, 1, 2, 3, 7})
    expect_error(broken_copy(dir, [mode](json& d) { d["meshes"][0]["primitives"][0]["mode"] = mode; }),
                 "/meshes/0/primitives/0/mode", "not supported");
}

TEST(GltfErrors, NoGeometry) {
  TempDir dir;
  expect_error(broken_copy(dir, [](json& d) { d["nodes"][0].erase("mesh"); }), "/scenes/0", "no geometry");
  expect_error(broken_copy(dir, [](json& d) { d["scenes"][0]["nodes"] = json::array(); }), "/scenes/0", "no geometry");
}

TEST(GltfErrors, MalformedJson) {
  TempDir dir;
  const auto text = read_bytes(data_dir() + kPlane);
  write_bytes(dir.file("bad.gltf"),
              std::vector<unsigned char>(text.begin(), text.begin() + static_cast<long>(text.size() / 2)));
  expect_error(dir.file("bad.gltf"), "", "tinygltf");
  write_text(dir.file("empty.gltf"), "");
  expect_error(dir.file("empty.gltf"), "", "tinygltf");
  expect_error(dir.file("does_not_exist.gltf"), "", "cannot open");
}

TEST(GltfErrors, StructuralErrorsNamePointers) {
  TempDir dir;
  expect_error(broken_copy(dir, [](json& d) { d["meshes"][0]["primitives"][0]["attributes"].erase("POSITION"); }),
               "/meshes/0/primitives/0/attributes", "POSITION");
  expect_error(broken_copy(dir, [](json& d) { d["meshes"][0]["primitives"][0]["material"] = 5; }),
               "/meshes/0/primitives/0/material");
  expect_error(broken_copy(dir, [](json& d) { d["accessors"][0]["type"] = "VEC2"; }), "/accessors/0", "type");
  expect_error(broken_copy(dir, [](json& d) { d["accessors"][0]["componentType"] = 5123; }), "/accessors/0",
               "componentType");
  expect_error(broken_copy(dir, [](json& d) { d["accessors"][1]["componentType"] = 5126; }), "/accessors/1",
               "componentType");
  expect_error(broken_copy(dir, [](json& d) { d["nodes"][0]["children"] = {0}; }), "/nodes/0/children/0",
               "node cycle 0 -> 0");
  expect_error(broken_copy(dir, [](json& d) { d["scene"] = 4; }), "/scene");
  expect_error(broken_copy(dir,
                           [](json& d) {
                             d["materials"] = {{{"pbrMetallicRoughness", {{"roughnessFactor", 2}}}}};
                           }),
               "/materials/0/pbrMetallicRoughness/roughnessFactor", "[0, 1]");
  expect_error(broken_copy(dir, [](json& d) { d["nodes"][0]["rotation"] = {0, 0, 0, 0}; }), "/nodes/0/rotation");
}

TEST(GltfErrors, IndexCountNotMultipleOfThree) {
  TempDir dir;
  expect_error(broken_copy(dir, [](json& d) { d["accessors"][1]["count"] = 5; }), "/accessors/1/count",
               "multiple of 3");
}

// A material's base colour texture whose image file does not exist.
TEST(GltfErrors, MissingTextureImage) {
  TempDir dir;
  GltfBuilder b;
  b.doc["images"] = json::array({json{{"uri", "missing.png"}}});
  b.doc["textures"] = json::array({json{{"source", 0}}});
  b.doc["materials"] = json::array({json{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()), -1, -1, 0)}});
  expect_error(b.write(dir, "noimg"), "/images/0", "could not be loaded");
}

TEST(GltfErrors, TwoFlaggedEmitters) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["extensions"] = {{"KHR_lights_punctual",
                          {{"lights", json::array({json{{"type", "point"}, {"extras", {{"tof_emitter", true}}}}})}}}};
  b.node({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  b.node({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  expect_error(b.write(dir, "two"), "/nodes/2", "second light");
}

TEST(GltfErrors, TruncatedGlb) {
  TempDir dir;
  const auto glb = read_bytes(data_dir() + "BoxTextured_glb/BoxTextured.glb");
  // Cut inside the BIN chunk: header and chunk lengths now exceed the file.
  write_bytes(dir.file("cut.glb"), std::vector<unsigned char>(glb.begin(), glb.end() - 100));
  expect_error(dir.file("cut.glb"), "", "truncated GLB");
  // A valid GLB container whose BIN chunk is 4 bytes shorter than buffer 0's byteLength.
  auto shrunk = glb;
  const std::uint32_t json_len = le32(&glb[12]);
  const std::size_t bin_hdr = 20 + json_len;
  const std::uint32_t bin_len = le32(&glb[bin_hdr]) - 4;
  const std::uint32_t total = static_cast<std::uint32_t>(glb.size()) - 4;
  std::memcpy(&shrunk[8], &total, 4);
  std::memcpy(&shrunk[bin_hdr], &bin_len, 4);
  shrunk.resize(total);
  write_bytes(dir.file("short.glb"), shrunk);
  expect_error(dir.file("short.glb"), "/buffers/0", "BIN chunk");
}

TEST(GltfErrors, GlbDetectedByMagicNotExtension) {
  TempDir dir;
  write_bytes(dir.file("binary.gltf"), read_bytes(data_dir() + "BoxTextured_glb/BoxTextured.glb"));
  EXPECT_EQ(load_gltf(dir.file("binary.gltf")).textures.size(), 1u);
}

// Every loaded scene must be free of NaN and index errors.
void expect_sane(const Scene& s) {
  for (const Mesh& m : s.meshes) {
    ASSERT_EQ(m.normals.size(), m.positions.size());
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) ASSERT_LT(t[k], m.positions.size());
    for (std::size_t i = 0; i < m.positions.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        ASSERT_TRUE(std::isfinite(m.positions[i][k]));
        ASSERT_TRUE(std::isfinite(m.normals[i][k]));
      }
  }
}

// Load `bytes` written as `name`; only success or SceneError is acceptable.
void load_or_scene_error(const TempDir& dir, const std::string& name, const std::vector<unsigned char>& bytes,
                         int* errors) {
  write_bytes(dir.file(name), bytes);
  try {
    expect_sane(load_gltf(dir.file(name)));
  } catch (const SceneError& e) {
    ++*errors;
    ASSERT_EQ(std::string(e.what()).rfind(dir.file(name) + ": ", 0), 0u) << e.what();
  } catch (const std::exception& e) {
    FAIL() << "non-SceneError exception: " << e.what();
  }
}

// Truncation at many offsets and byte corruption of a text glTF (embedded buffer), a GLB with
// an embedded PNG, and the external .bin of an indexed mesh. Deterministic (fixed offsets and
// values); the sanitizer build turns memory errors into failures.
TEST(GltfErrors, TruncationAndCorruptionNeverCrash) {
  TempDir dir;
  int errors = 0, loads = 0;
  const char* values = "\0\xff}]\":,9-e";
  for (const char* f : {"Box_embedded/Box.gltf", "BoxTextured_glb/BoxTextured.glb"}) {
    const auto src = read_bytes(data_dir() + f);
    const std::string name = std::string("fuzz") + (src[0] == 'g' ? ".glb" : ".gltf");
    const std::size_t step = std::max<std::size_t>(1, src.size() / 150);
    for (std::size_t cut = 0; cut < src.size(); cut += step, ++loads)
      load_or_scene_error(dir, name, std::vector<unsigned char>(src.begin(), src.begin() + static_cast<long>(cut)),
                          &errors);
    for (std::size_t off = 0, k = 0; off < src.size(); off += step / 2 + 1, ++k, ++loads) {
      auto bytes = src;
      bytes[off] = static_cast<unsigned char>(values[k % 10]);
      load_or_scene_error(dir, name, bytes, &errors);
    }
  }
  // The indexed plane's .bin: every byte of indices and positions set to 0xff in turn.
  const auto bin = plane_bin();
  const json doc = read_json(data_dir() + kPlane);
  write_text(dir.file("plane.gltf"), doc.dump());
  for (std::size_t off = 0; off < bin.size(); ++off, ++loads) {
    auto bytes = bin;
    bytes[off] = 0xff;
    write_bytes(dir.file(doc["buffers"][0]["uri"].get<std::string>()), bytes);
    try {
      expect_sane(load_gltf(dir.file("plane.gltf")));
    } catch (const SceneError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 0);
  EXPECT_LT(errors, loads);  // some corruptions (e.g. inside a float mantissa) still load
}

}  // namespace
}  // namespace tof::scene::test
