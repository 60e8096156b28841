// Plain scene description: what a glTF file says, flattened to world space.
// No Embree, no tinygltf types. Produced by the loader (gltf_loader.h) or built by
// hand in tests; consumed by the render scene (sim/render).
//
// Units: metres, radians; emitter intensity in W/sr (glTF's candela value is read
// as radiant intensity; no photometric conversion). Colours are linear RGB.
// Coordinates follow glTF: right-handed, +Y up; a camera looks along its local -Z.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace tof::scene {

// Admissible ranges of what a scene may contain (docs/scenes.md, "Limits"). The loader refuses
// anything outside them with the JSON pointer and the range; the renderer checks the camera and
// emitter it is given (from the CLI, a rig or a dataset pose) against the same limits.
// Coordinates: the ray tracer works in float; at 1e7 m a float's spacing is 1 m, beyond it
// positions lose even metre precision, and Embree's own range (~1.8e18) is left long before
// float overflows.
inline constexpr double kMaxCoordinate = 1e7;                      // |x|, |y|, |z| of vertices, camera, emitter (m)
inline constexpr double kMinYfov = 1e-5;                           // rad; fx = (H/2) / tan(yfov/2) stays finite
inline constexpr double kMaxYfov = 3.14159265358979323846 - 1e-5;  // rad
inline constexpr double kMaxIntensity = 1e12;                      // W/sr; radiance I / r^2 stays inside float
inline constexpr double kMaxTexcoord = 1e4;                        // |u|, |v|: a float keeps 1e-3 of a repeat
inline constexpr double kMinLifetime = 1e-15;                      // s, fluorescence lifetime
inline constexpr double kMaxLifetime = 1.0;                        // s; 10 lifetimes of path length stay finite
inline constexpr double kMinSigma = 1e-6;                          // 1/m; a medium coefficient is 0 or in
inline constexpr double kMaxSigma = 1e9;                           //   [kMinSigma, kMaxSigma] (free flights bounded)
inline constexpr double kMinAttenuationDistance = 1e-9;            // m, KHR_materials_volume
inline constexpr double kMaxIor = 10.0;                            // KHR_materials_ior upper bound
inline constexpr std::uint64_t kMaxTexturePixels = std::uint64_t(1) << 26;  // 64 Mpx (1 GiB as float RGBA)

// Where an entity came from: a file and a JSON pointer into it ("/materials/2").
struct SourceLoc {
  std::string file;
  std::string pointer;
  // "file: pointer" (or just "file" when the pointer is empty).
  std::string str() const { return pointer.empty() ? file : file + ": " + pointer; }
};

// The one error type of scene loading. what() reads
// "room.gltf: /materials/2/pbrMetallicRoughness/roughnessFactor: expected a number in [0, 1], got 2".
class SceneError : public std::runtime_error {
 public:
  SceneError(SourceLoc loc, const std::string& message)
      : std::runtime_error(loc.str() + ": " + message), loc_(std::move(loc)), message_(message) {}
  const SourceLoc& where() const { return loc_; }
  const std::string& message() const { return message_; }

 private:
  SourceLoc loc_;
  std::string message_;
};

// A decoded texture, linear RGBA float, row 0 = top of the image (glTF uv v = 0 is the top).
struct Texture {
  int width = 0;
  int height = 0;
  std::vector<float> rgba;  // width * height * 4, linear (sRGB decoded for colour textures)
  SourceLoc loc;
  // Bilinear lookup with REPEAT wrapping (the glTF default sampler). uv in glTF convention.
  glm::vec4 sample(glm::vec2 uv) const;
};

// KHR_materials_transmission (+ KHR_materials_ior, KHR_materials_volume): a dielectric whose
// transmissive fraction `factor` is a smooth interface (docs/materials.md).
struct Transmission {
  float factor = 0.0f;      // transmissionFactor in [0, 1]
  float ior = 1.5f;         // KHR_materials_ior/ior (>= 1; glTF default 1.5)
  bool thin_walled = true;  // true without KHR_materials_volume or with thicknessFactor 0
  // KHR_materials_volume (only meaningful when !thin_walled):
  float thickness = 0.0f;                                               // thicknessFactor, metres (>= 0)
  float attenuation_distance = std::numeric_limits<float>::infinity();  // metres (> 0)
  glm::vec3 attenuation_color{1.0f};  // in [0, 1]; Beer-Lambert sigma = -ln(colour) / distance
};

// KHR_materials_diffuse_transmission: fraction of the diffuse lobe transmitted to the back side.
struct DiffuseTransmission {
  float factor = 0.0f;    // diffuseTransmissionFactor in [0, 1]
  glm::vec3 color{1.0f};  // diffuseTransmissionColorFactor in [0, 1]
};

// TOF_materials_fluorescence (project extension, docs/materials.md): light absorbed by the
// surface is re-emitted Lambertian after an exponentially distributed delay of mean lifetime_s.
struct Fluorescence {
  double lifetime_s = 0.0;     // mean emission delay tau, seconds (> 0)
  double quantum_yield = 1.0;  // photons emitted per photon absorbed, in (0, 1]
};

// TOF_materials_subsurface (project extension, docs/materials.md): a homogeneous scattering
// medium fills the closed mesh; its surface is a smooth dielectric interface of index
// Material::ior. Henyey-Greenstein phase function of asymmetry g.
struct Subsurface {
  double sigma_s_per_m = 0.0;  // scattering coefficient, 1/m (>= 0)
  double sigma_a_per_m = 0.0;  // absorption coefficient, 1/m (>= 0)
  double g = 0.0;              // HG asymmetry in (-1, 1)
};

// pbrMetallicRoughness. Texture indices refer to Scene::textures, -1 when absent.
struct Material {
  std::string name;
  glm::vec3 base_color{1.0f};  // baseColorFactor (rgb); alpha ignored (opaque)
  int base_color_texture = -1;
  int base_color_texcoord = 0;
  float metallic = 1.0f;                // glTF default 1
  float roughness = 1.0f;               // glTF default 1 (perceptual roughness; GGX alpha = roughness^2)
  int metallic_roughness_texture = -1;  // B = metallic, G = roughness (glTF)
  bool double_sided = false;
  // Names of the supported KHR_materials_* extensions the material carries.
  std::vector<std::string> extensions;
  // Set when KHR_materials_transmission is present (ior / volume read into it).
  std::optional<Transmission> transmission;
  // Set when KHR_materials_diffuse_transmission is present (parsed; not rendered yet).
  std::optional<DiffuseTransmission> diffuse_transmission;
  // KHR_materials_ior/ior whether or not the material transmits (default 1.5): the interface
  // index of a subsurface medium.
  float ior = 1.5f;
  // Project extensions; a scene without them never enters their code.
  std::optional<Fluorescence> fluorescence;  // TOF_materials_fluorescence
  std::optional<Subsurface> subsurface;      // TOF_materials_subsurface
  SourceLoc loc;
};

// One triangle primitive in world space. normals always present (generated when missing:
// area-weighted vertex normals of the transformed mesh); uvs empty when the file has none.
struct Mesh {
  std::string name;
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec2> uvs;  // TEXCOORD_0, may be empty
  std::vector<glm::uvec3> triangles;
  int material = -1;  // index into Scene::materials; -1 = glTF default material
  int object_id = 0;  // glTF node index the primitive was instanced by
  SourceLoc loc;      // "/meshes/i/primitives/j"
};

// A pinhole camera. camera_to_world maps camera space (looks -Z, +Y up, +X right) to world.
struct Camera {
  glm::dmat4 camera_to_world{1.0};
  double yfov = 0.8;        // vertical field of view, radians
  double aspect_ratio = 0;  // width / height from the file; 0 = take it from the image size
  double znear = 0.01;
  SourceLoc loc;  // "/nodes/i" (or "command line" / rig file)
};

// The ToF illuminator: a point or spot source of radiant intensity I(theta) = intensity *
// profile(theta), theta measured from `direction`.
struct Emitter {
  enum class Type { Point, Spot };
  enum class Profile {
    Uniform,      // profile = 1 inside the cone
    KhrSpot,      // KHR_lights_punctual smooth falloff between inner and outer cone angles
    CosinePower,  // profile = cos(theta)^exponent inside the cone
  };
  Type type = Type::Point;
  glm::dvec3 position{0.0};
  glm::dvec3 direction{0.0, 0.0, -1.0};  // unit; only used by spots
  double intensity = 1.0;                // W/sr on the axis
  glm::dvec3 color{1.0};                 // relative spectral weights (rgb); ToF uses the mean
  Profile profile = Profile::Uniform;
  double inner_cone = 0.0;      // radians (KhrSpot)
  double outer_cone = kHalfPi;  // radians; a Point ignores it
  double exponent = 1.0;        // CosinePower
  SourceLoc loc;
  static constexpr double kHalfPi = 1.57079632679489661923;
};

// Axis-aligned bounds of all geometry, world space.
struct Bounds {
  glm::dvec3 lo{0.0};
  glm::dvec3 hi{0.0};
};

struct Scene {
  std::string file;  // the file it was loaded from
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::optional<Camera> camera;    // the first perspective camera node of the default scene
  std::optional<Emitter> emitter;  // a KHR_lights_punctual light with extras.tof_emitter = true
  Bounds bounds;                   // of meshes; set by the loader (or compute_bounds)
  // Non-fatal remarks of the loader ("file: pointer: message"): ignored features such as
  // skins, morph targets, texCoord > 0, orthographic cameras, tinygltf warnings.
  std::vector<std::string> warnings;
};

// Recomputes scene.bounds from its meshes.
void compute_bounds(Scene& scene);

}  // namespace tof::scene
