// Hostile files the loader must refuse with the file and JSON pointer, never hang on, crash on,
// or load into a scene whose values overflow downstream; and the content it drops, which must
// be a warning. Limits: scene.h and docs/scenes.md ("Limits").
#include <sys/stat.h>

#include <cmath>
#include <limits>

#include "gltf_builder.h"

namespace tof::scene::test {
namespace {

json lights_ext(json lights) { return {{"KHR_lights_punctual", {{"lights", std::move(lights)}}}}; }

bool has_warning(const Scene& s, const std::string& a, const std::string& b = "") {
  for (const std::string& w : s.warnings)
    if (w.find(a) != std::string::npos && w.find(b) != std::string::npos) return true;
  return false;
}

// --- Files that are not regular files (each would block or never end before the fix) ---

TEST(GltfLimits, ImageUriNamingFifoIsRefusedEvenWhenUnused) {
  TempDir dir;
  ASSERT_EQ(::mkfifo(dir.file("pipe.png").c_str(), 0600), 0);
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["images"] = json::array({json{{"uri", "pipe.png"}}});  // no material uses it
  expect_error(b.write(dir, "fifo"), "/images/0/uri", "a FIFO");
}

TEST(GltfLimits, BufferUriNamingFifoIsRefused) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  const std::string path = b.write(dir, "buf");
  std::filesystem::remove(dir.file("buf.bin"));
  ASSERT_EQ(::mkfifo(dir.file("buf.bin").c_str(), 0600), 0);
  expect_error(path, "/buffers/0/uri", "a FIFO");
}

TEST(GltfLimits, SceneThatIsADeviceOrFifoIsRefused) {
  expect_error("/dev/zero", "", "a character device");
  TempDir dir;
  ASSERT_EQ(::mkfifo(dir.file("scene.gltf").c_str(), 0600), 0);
  expect_error(dir.file("scene.gltf"), "", "a FIFO");
  expect_error(dir.path.string(), "", "a directory");
}

// A PNG whose header declares 100000 x 100000 pixels (4e10 bytes decoded) is not handed to the
// decoder: a warning names the size, and a material using it fails at /images/0.
TEST(GltfLimits, HugePngIsNotDecoded) {
  TempDir dir;
  std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
  for (int k = 0; k < 2; ++k) png.insert(png.end(), {0x00, 0x01, 0x86, 0xA0});  // 100000, big endian
  png.insert(png.end(), {8, 6, 0, 0, 0, 0, 0, 0, 0});                           // RGBA8, CRC unchecked
  static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string enc;
  for (std::size_t i = 0; i < png.size(); i += 3) {
    const unsigned v =
        (png[i] << 16) | ((i + 1 < png.size() ? png[i + 1] : 0) << 8) | (i + 2 < png.size() ? png[i + 2] : 0);
    enc += b64[(v >> 18) & 63];
    enc += b64[(v >> 12) & 63];
    enc += i + 1 < png.size() ? b64[(v >> 6) & 63] : '=';
    enc += i + 2 < png.size() ? b64[v & 63] : '=';
  }
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["images"] = json::array({json{{"uri", "data:image/png;base64," + enc}}});
  const Scene s = load_gltf(b.write(dir, "huge"));
  EXPECT_TRUE(has_warning(s, "100000 x 100000 pixels exceed the limit")) << ::testing::PrintToString(s.warnings);
}

// A relative image URI is relative to the glTF file only: tinygltf also looked in the working
// directory and silently used a same-named image found there.
TEST(GltfLimits, ImageUriNotSearchedInWorkingDirectory) {
  TempDir dir;
  std::filesystem::create_directories(dir.path / "cwd");
  std::filesystem::copy_file(data_dir() + "AttenuationTest_transmission_volume/PlainGrid.png",
                             dir.path / "cwd" / "tex.png");
  GltfBuilder b;
  const int uv = b.vec2({{0, 0}, {1, 0}, {0, 1}});
  b.doc["images"] = json::array({json{{"uri", "tex.png"}}});  // not beside the file
  b.doc["textures"] = json::array({json{{"source", 0}}});
  b.doc["materials"] = json::array({json{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()), -1, -1, 0, -1, uv)}});
  const std::string path = b.write(dir, "tex");
  const auto old = std::filesystem::current_path();
  std::filesystem::current_path(dir.path / "cwd");
  expect_error(path, "/images/0", "could not be loaded");
  std::filesystem::current_path(old);
}

// --- Coordinates outside |x| <= 1e7 m (Embree aborted at 1e19 before) ---

TEST(GltfLimits, NodeTranslationOutOfRangeNamesTheNode) {
  TempDir dir;
  GltfBuilder b;
  const int mesh = b.mesh(b.vec3(unit_triangle()));
  b.node({{"mesh", mesh}});
  b.node({{"mesh", mesh}, {"translation", {1e30, 0, 0}}});
  expect_error(b.write(dir, "far"), "/nodes/1", "outside the supported range");
  b.doc["nodes"][1]["translation"] = {0, 18446744073709551616.0, 0};  // 2^64
  expect_error(b.write(dir, "far64"), "/nodes/1", "outside the supported range");
  b.doc["nodes"][1]["translation"] = {0, 0, 9.9e6};  // inside: loads
  EXPECT_EQ(load_gltf(b.write(dir, "near")).meshes.size(), 2u);
}

TEST(GltfLimits, PositionOutOfRangeNamesTheAccessor) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3({{0, 0, 0}, {2e7f, 0, 0}, {0, 1, 0}}))}});
  expect_error(b.write(dir, "pos"), "/accessors/0", "outside [-10000000, 10000000] m");
}

TEST(GltfLimits, CameraAndLightOutOfRangeNameTheirNodes) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["cameras"] = json::array({json{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}}});
  const int cam = b.node({{"camera", 0}, {"translation", {1e19, 0, 2}}});
  expect_error(b.write(dir, "cam"), "/nodes/" + std::to_string(cam), "places the camera at (1e+19, 0, 2)");
  b.doc["nodes"][cam]["translation"] = {0, 0, 2};
  b.doc["extensions"] = lights_ext(json::array({json{{"type", "point"}, {"extras", {{"tof_emitter", true}}}}}));
  const int light = b.node({{"translation", {0, -1e19, 0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  expect_error(b.write(dir, "light"), "/nodes/" + std::to_string(light), "places the light at");
}

// --- Values that overflowed to Inf / null downstream ---

TEST(GltfLimits, LightIntensityAndColourRanges) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["extensions"] =
      lights_ext(json::array({json{{"type", "point"}, {"intensity", 1e308}, {"extras", {{"tof_emitter", true}}}}}));
  b.node({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  expect_error(b.write(dir, "i"), "/extensions/KHR_lights_punctual/lights/0/intensity",
               "[0, 1e+12] (W/sr), got 1e+308");
  b.doc["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = 1;
  b.doc["extensions"]["KHR_lights_punctual"]["lights"][0]["color"] = {1, 1e308, 1};
  expect_error(b.write(dir, "c"), "/extensions/KHR_lights_punctual/lights/0/color/1", "[0, 1], got 1e+308");
}

TEST(GltfLimits, TexcoordOutOfRange) {
  TempDir dir;
  GltfBuilder b;
  const int uv = b.vec2({{0, 0}, {3e38f, 0}, {0, 1}});
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()), -1, -1, -1, -1, uv)}});
  expect_error(b.write(dir, "uv"), "/accessors/0", "at element 1 is outside [-10000, 10000]");
}

TEST(GltfLimits, TinyYfovRefused) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["cameras"] = json::array({json{{"type", "perspective"}, {"perspective", {{"yfov", 1e-320}, {"znear", 0.1}}}}});
  b.node({{"camera", 0}, {"translation", {0, 0, 2}}});
  expect_error(b.write(dir, "fov"), "/cameras/0/perspective/yfov", "expected a number in [1e-05,");
}

// The texture lookup itself stays finite for any finite uv (defence beyond the loader's bound).
TEST(GltfLimits, TextureSampleFiniteForHugeUv) {
  Texture t;
  t.width = 2;
  t.height = 2;
  t.rgba = {0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 1};
  for (float u : {3e38f, -3e38f, 1e10f, 0.25f}) {
    const glm::vec4 c = t.sample({u, 0.25f});
    for (int k = 0; k < 4; ++k) EXPECT_TRUE(std::isfinite(c[k])) << u;
  }
}

// --- Accessor problems tinygltf reported without a pointer ---

TEST(GltfLimits, PrimitiveAccessorIndicesOutOfRangeNamePointer) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["meshes"][0]["primitives"][0]["indices"] = 99;
  expect_error(b.write(dir, "ind"), "/meshes/0/primitives/0/indices", "accessor index 99 out of range (1 accessors)");
  b.doc["meshes"][0]["primitives"][0].erase("indices");
  b.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 7;
  expect_error(b.write(dir, "attr"), "/meshes/0/primitives/0/attributes/NORMAL", "accessor index 7 out of range");
}

TEST(GltfLimits, AccessorFieldsNamePointer) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["accessors"][0]["componentType"] = 5124;  // INT: not a glTF 2.0 component type
  expect_error(b.write(dir, "ct"), "/accessors/0/componentType", "got 5124");
  b.doc["accessors"][0]["componentType"] = 5126;
  b.doc["accessors"][0].erase("count");
  expect_error(b.write(dir, "count"), "/accessors/0", "missing required property 'count'");
  b.doc["accessors"][0]["count"] = 3;
  b.doc["accessors"][0]["type"] = "VEC5";
  expect_error(b.write(dir, "type"), "/accessors/0/type", "VEC5");
  b.doc["accessors"][0]["type"] = "VEC3";
  b.doc["accessors"][0]["bufferView"] = 4;
  expect_error(b.write(dir, "view"), "/accessors/0/bufferView", "out of range");
  b.doc["accessors"][0]["bufferView"] = 0;
  b.doc["accessors"][0]["count"] = 4;
  expect_error(b.write(dir, "len"), "/accessors/0", "has byteLength 36");
  // An index accessor without a bufferView (tinygltf: "accessor[1] invalid bufferView").
  b.doc["accessors"][0]["count"] = 3;
  b.doc["accessors"].push_back({{"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}});
  b.doc["meshes"][0]["primitives"][0]["indices"] = 1;
  expect_error(b.write(dir, "noview"), "/accessors/1", "has no bufferView");
  // A sparse object without indices (tinygltf: "the sparse object of this accessor doesn't have
  // indices").
  b.doc["meshes"][0]["primitives"][0].erase("indices");
  b.doc["accessors"][0]["sparse"] = {{"count", 1}, {"values", {{"bufferView", 0}}}};
  expect_error(b.write(dir, "sparse"), "/accessors/0/sparse", "missing required property 'indices'");
}

// tinygltf ignored a property of the wrong type without a word: the node stayed at the origin,
// the children vanished. Each is now an error at its pointer.
TEST(GltfLimits, WrongPropertyTypesNamePointer) {
  TempDir dir;
  GltfBuilder b;
  const int mesh = b.mesh(b.vec3(unit_triangle()));
  b.node({{"mesh", mesh}});
  b.doc["nodes"][0]["translation"] = {"a", 0, 0};
  expect_error(b.write(dir, "t"), "/nodes/0/translation/0", "expected a number, got \"a\"");
  b.doc["nodes"][0].erase("translation");
  b.doc["nodes"][0]["children"] = "x";
  expect_error(b.write(dir, "c"), "/nodes/0/children", "expected an array");
  b.doc["nodes"][0].erase("children");
  b.doc["nodes"][0]["mesh"] = "x";
  expect_error(b.write(dir, "m"), "/nodes/0/mesh", "expected a non-negative integer");
  b.doc["nodes"][0]["mesh"] = mesh;
  b.doc["materials"] = json::array({json{{"pbrMetallicRoughness", 3}}});
  expect_error(b.write(dir, "p"), "/materials/0/pbrMetallicRoughness", "expected an object");
  b.doc.erase("materials");
  b.doc["images"] = json::array({json::object()});
  expect_error(b.write(dir, "i"), "/images/0", "needs a 'uri' or a 'bufferView'");
  b.doc.erase("images");
  b.doc["extensions"] = {{"KHR_lights_punctual", {{"lights", json::array({json::object()})}}}};
  expect_error(b.write(dir, "l"), "/extensions/KHR_lights_punctual/lights/0", "missing required property 'type'");
}

// --- Dropped content: an error (cycle) or a warning (unreached nodes, unflagged lights) ---

TEST(GltfLimits, NodeCycleWithoutScenesIsAnError) {
  TempDir dir;
  GltfBuilder b;
  const int mesh = b.mesh(b.vec3(unit_triangle()));
  b.doc.erase("scenes");
  b.doc.erase("scene");
  b.node({{"mesh", mesh}, {"children", {1}}}, false);  // floor
  b.node({{"mesh", mesh}, {"children", {0}}}, false);  // walls: 0 -> 1 -> 0
  expect_error(b.write(dir, "cycle"), "/nodes/1/children/0", "node cycle 0 -> 1 -> 0");
}

TEST(GltfLimits, NodesOutsideTheSceneAreWarned) {
  TempDir dir;
  GltfBuilder b;
  const int mesh = b.mesh(b.vec3(unit_triangle()));
  b.node({{"mesh", mesh}});
  b.node({{"mesh", mesh}, {"translation", {0, 0, 1}}}, false);  // in no scene
  const Scene s = load_gltf(b.write(dir, "unreached"));
  EXPECT_EQ(s.meshes.size(), 1u);
  EXPECT_TRUE(has_warning(s, "/scenes/0", "/nodes/1 (mesh)")) << ::testing::PrintToString(s.warnings);
}

TEST(GltfLimits, AnimationsAreWarned) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["animations"] = json::array({json{{"channels", json::array()}, {"samplers", json::array()}}});
  const Scene s = load_gltf(b.write(dir, "anim"));
  EXPECT_TRUE(has_warning(s, "/animations", "1 animation(s) ignored")) << ::testing::PrintToString(s.warnings);
}

TEST(GltfLimits, UnflaggedLightIsWarnedWithHowToUseIt) {
  TempDir dir;
  GltfBuilder b;
  b.node({{"mesh", b.mesh(b.vec3(unit_triangle()))}});
  b.doc["extensions"] = lights_ext(json::array({json{{"type", "point"}, {"intensity", 100}}}));  // Blender's export
  b.node({{"translation", {0, 0, 3}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  const Scene s = load_gltf(b.write(dir, "light"));
  EXPECT_FALSE(s.emitter.has_value());
  EXPECT_TRUE(has_warning(s, "/extensions/KHR_lights_punctual/lights/0", "/nodes/1"))
      << ::testing::PrintToString(s.warnings);
  EXPECT_TRUE(has_warning(s, "/extensions/KHR_lights_punctual/lights/0", "tof_emitter"));
}

}  // namespace
}  // namespace tof::scene::test
