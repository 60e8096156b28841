// The seven seed scenes (scenes/*.gltf written by tools/scenes/make_seed_scenes.py)
// against the experiments of the seeds (docs/scenes.md, thesis ch. 3-6) and
// docs/scenes.md. Geometry is checked by this file's own ray casting (Moeller-Trumbore in
// double precision over the loaded triangles), materials through the loader and through the
// file's JSON read independently (test_util.h).
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "test_util.h"

namespace tof::scene::test {
namespace {

const char* const kSeedScenes[] = {"sheets-mit",        "unicorn-plexi-wall", "diffuser-placard", "acrylic-mannequin",
                                   "quantum-dot-slide", "cornell-corner",     "wax-slab"};

struct Hit {
  double t;
  int mesh;           // index into Scene::meshes
  glm::dvec3 normal;  // geometric normal (b - a) x (c - a), normalised
};

// Every triangle crossed by the ray o + t d, t > 1e-9, both sides, sorted by t
// (Moeller & Trumbore 1997).
std::vector<Hit> cast(const Scene& s, const glm::dvec3& o, const glm::dvec3& d) {
  std::vector<Hit> hits;
  for (size_t m = 0; m < s.meshes.size(); ++m) {
    const Mesh& mesh = s.meshes[m];
    for (const auto& tri : mesh.triangles) {
      const glm::dvec3 a(mesh.positions[tri.x]), b(mesh.positions[tri.y]), c(mesh.positions[tri.z]);
      const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
      const double det = glm::dot(e1, p);
      if (std::abs(det) < 1e-14) continue;
      const glm::dvec3 q = o - a;
      const double u = glm::dot(q, p) / det;
      if (u < 0 || u > 1) continue;
      const glm::dvec3 r = glm::cross(q, e1);
      const double v = glm::dot(d, r) / det;
      if (v < 0 || u + v > 1) continue;
      const double t = glm::dot(e2, r) / det;
      if (t > 1e-9) hits.push_back({t, static_cast<int>(m), glm::normalize(glm::cross(e1, e2))});
    }
  }
  std::sort(hits.begin(), hits.end(), [](const Hit& x, const Hit& y) { return x.t < y.t; });
  // A ray through a shared edge hits both triangles: keep one hit per (mesh, distance).
  std::vector<Hit> out;
  for (const Hit& h : hits)
    if (out.empty() || out.back().mesh != h.mesh || h.t - out.back().t > 1e-7) out.push_back(h);
  return out;
}

glm::dvec3 cam_pos(const Camera& c) { return glm::dvec3(c.camera_to_world[3]); }
glm::dvec3 cam_fwd(const Camera& c) { return -glm::dvec3(c.camera_to_world[2]); }
// Direction through the image point (sx, sy) in [-1, 1]^2 (x right, y up) of the frustum.
glm::dvec3 cam_dir(const Camera& c, double sx, double sy) {
  const double ty = std::tan(c.yfov / 2), tx = ty * (c.aspect_ratio > 0 ? c.aspect_ratio : 1.0);
  return glm::normalize(cam_fwd(c) + sx * tx * glm::dvec3(c.camera_to_world[0]) +
                        sy * ty * glm::dvec3(c.camera_to_world[1]));
}

int mesh_index(const Scene& s, const std::string& name) {
  for (size_t i = 0; i < s.meshes.size(); ++i)
    if (s.meshes[i].name == name) return static_cast<int>(i);
  ADD_FAILURE() << "no mesh named " << name << " in " << s.file;
  return -1;
}

const Material& material_of(const Scene& s, const std::string& mesh) {
  static const Material kNone;
  const int i = mesh_index(s, mesh);
  if (i < 0 || s.meshes[static_cast<size_t>(i)].material < 0) return kNone;
  return s.materials[static_cast<size_t>(s.meshes[static_cast<size_t>(i)].material)];
}

// The JSON material object of glTF mesh `mesh` (first primitive), read without the loader.
json json_material(const json& doc, const std::string& mesh) {
  for (const auto& m : doc.at("meshes"))
    if (m.value("name", "") == mesh)
      return doc.at("materials").at(m.at("primitives").at(0).at("material").get<size_t>());
  ADD_FAILURE() << "no mesh " << mesh;
  return json::object();
}

bool has_extension(const Material& m, const std::string& name) {
  return std::find(m.extensions.begin(), m.extensions.end(), name) != m.extensions.end();
}

std::vector<std::string> string_list(const json& doc, const char* key) {
  std::vector<std::string> v;
  if (doc.contains(key))
    for (const auto& e : doc.at(key)) v.push_back(e.get<std::string>());
  return v;
}

// Signed volume of a closed mesh (divergence theorem): positive when its normals face out.
double volume(const Mesh& m) {
  double v = 0;
  for (const auto& t : m.triangles)
    v +=
        glm::dot(glm::dvec3(m.positions[t.x]), glm::cross(glm::dvec3(m.positions[t.y]), glm::dvec3(m.positions[t.z]))) /
        6.0;
  return v;
}

// Connected components of a mesh's triangles (joined by shared vertex positions): the number
// of separate block letters in a text mesh.
int components(const Mesh& m) {
  using P = std::tuple<float, float, float>;
  std::map<P, int> id;
  std::vector<int> parent;
  auto find = [&](int x) {
    while (parent[static_cast<size_t>(x)] != x)
      x = parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
    return x;
  };
  auto vid = [&](const glm::vec3& p) {
    auto [it, fresh] = id.try_emplace(P(p.x, p.y, p.z), static_cast<int>(parent.size()));
    if (fresh) parent.push_back(it->second);
    return it->second;
  };
  for (const auto& t : m.triangles) {
    const int a = vid(m.positions[t.x]), b = vid(m.positions[t.y]), c = vid(m.positions[t.z]);
    parent[static_cast<size_t>(find(b))] = find(a);
    parent[static_cast<size_t>(find(c))] = find(a);
  }
  std::set<int> roots;
  for (size_t i = 0; i < parent.size(); ++i) roots.insert(find(static_cast<int>(i)));
  return static_cast<int>(roots.size());
}

double area(const Mesh& m) {
  double a = 0;
  for (const auto& t : m.triangles)
    a += 0.5 * glm::length(glm::cross(glm::dvec3(m.positions[t.y] - m.positions[t.x]),
                                      glm::dvec3(m.positions[t.z] - m.positions[t.x])));
  return a;
}

Scene load(const std::string& stem) {
  Scene s;
  EXPECT_NO_THROW(s = load_gltf(scenes_dir() + stem + ".gltf")) << stem;
  return s;
}

// Every seed scene loads without errors, has a perspective camera and a point/spot ToF
// emitter at the lens (docs/scenes.md: coaxial illuminator, "near the camera" in the task),
// only known keys (no "unknown" warning), normals agreeing with the winding, materials on
// every mesh, the project extensions only in extensionsUsed, and a rig of the same name whose
// resolution has the camera's aspect ratio.
TEST(SeedScenes, AllLoadWithCameraEmitterAndRig) {
  for (const char* stem : kSeedScenes) {
    SCOPED_TRACE(stem);
    Scene s;
    ASSERT_NO_THROW(s = load_gltf(scenes_dir() + stem + ".gltf"));
    ASSERT_TRUE(s.camera.has_value());
    ASSERT_TRUE(s.emitter.has_value());
    EXPECT_LT(glm::distance(s.emitter->position, cam_pos(*s.camera)), 0.05);
    EXPECT_GT(s.emitter->intensity, 0.0);
    for (const auto& w : s.warnings) EXPECT_EQ(w.find("unknown"), std::string::npos) << w;
    for (const auto& m : s.meshes) {
      ASSERT_GE(m.material, 0) << m.name;
      for (const auto& t : m.triangles) {
        const glm::vec3 g = glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
        EXPECT_GT(glm::dot(g, m.normals[t.x] + m.normals[t.y] + m.normals[t.z]), 0.0f) << m.name;
      }
    }
    const json doc = read_json(scenes_dir() + stem + ".gltf");
    const auto used = string_list(doc, "extensionsUsed");
    EXPECT_NE(std::find(used.begin(), used.end(), "KHR_lights_punctual"), used.end());
    for (const auto& r : string_list(doc, "extensionsRequired")) EXPECT_NE(r.rfind("TOF_", 0), 0u) << r;
    // Every material extension is declared in extensionsUsed (glTF 2.0 sec. 3.12).
    for (const auto& mat : doc.at("materials")) {
      if (!mat.contains("extensions")) continue;
      for (const auto& [name, v] : mat.at("extensions").items()) {
        EXPECT_NE(std::find(used.begin(), used.end(), name), used.end()) << name;
      }
    }
    const json rig = read_json(scenes_dir() + "rigs/" + stem + ".json");
    EXPECT_EQ(rig.at("name").get<std::string>(), stem);
    const double w = rig.at("width").get<double>(), h = rig.at("height").get<double>();
    EXPECT_NEAR(s.camera->aspect_ratio, w / h, 0.01 * w / h);
  }
}

// Thesis ch. 3 (docs/conventions.md): sheet at 0.3 m, a second sheet covering only the left half of
// the view between it and the wall, wall with grey text "MIT" at 8.1 m; K = 3 on the left,
// 2 on the right. Depths are z-depths along the camera axis (the camera looks down -Z).
TEST(SeedScenes, SheetsMitThreeLayersLeftTwoRight) {
  const Scene s = load("sheets-mit");
  ASSERT_TRUE(s.camera.has_value());
  const Camera& c = *s.camera;
  const glm::dvec3 o = cam_pos(c), f = cam_fwd(c);
  const int front = mesh_index(s, "sheet_front"), left = mesh_index(s, "sheet_left");
  for (double sy : {-0.8, 0.0, 0.7}) {
    for (double sx : {-0.9, -0.3, 0.3, 0.9}) {
      const glm::dvec3 d = cam_dir(c, sx, sy);
      const auto hits = cast(s, o, d);
      const bool lhs = sx < 0;
      ASSERT_EQ(hits.size(), lhs ? 3u : 2u) << sx << " " << sy;
      const double depth = glm::dot(d, f);
      EXPECT_EQ(hits[0].mesh, front);
      EXPECT_NEAR(hits[0].t * depth, 0.3, 1e-6);
      if (lhs) {
        EXPECT_EQ(hits[1].mesh, left);
        EXPECT_GT(hits[1].t * depth, 0.3 + 0.5);  // strictly between the two (depth not given)
        EXPECT_LT(hits[1].t * depth, 8.1 - 0.5);
      }
      EXPECT_NEAR(hits.back().t * depth, 8.1, 1e-5);
      EXPECT_NE(s.meshes[static_cast<size_t>(hits.back().mesh)].name.find("wall"), std::string::npos);
    }
  }
  // Both sheets: thin-walled semi-transparent dielectrics (0 < t < 1, KHR_materials_ior > 1).
  for (const char* name : {"sheet_front", "sheet_left"}) {
    const Material& m = material_of(s, name);
    ASSERT_TRUE(m.transmission.has_value()) << name;
    EXPECT_GT(m.transmission->factor, 0.0f);
    EXPECT_LT(m.transmission->factor, 1.0f);
    EXPECT_TRUE(m.transmission->thin_walled);
    EXPECT_GT(m.transmission->ior, 1.0f);
  }
  // "MIT": three separate block letters on the wall plane, in grey darker than the wall,
  // inside the view at 8.1 m, and the letters and the background tile the wall without
  // overlap (areas add up to the wall's bounding rectangle).
  const Mesh& text = s.meshes[static_cast<size_t>(mesh_index(s, "wall_text"))];
  const Mesh& bg = s.meshes[static_cast<size_t>(mesh_index(s, "wall"))];
  EXPECT_EQ(components(text), 3);
  const glm::vec3 ink = material_of(s, "wall_text").base_color, paper = material_of(s, "wall").base_color;
  EXPECT_LT(ink.x, paper.x);
  EXPECT_FLOAT_EQ(ink.x, ink.y);  // grey
  EXPECT_FLOAT_EQ(ink.y, ink.z);
  glm::dvec3 lo(1e30), hi(-1e30);
  for (const auto* m : {&text, &bg})
    for (const auto& p : m->positions) {
      lo = glm::min(lo, glm::dvec3(p));
      hi = glm::max(hi, glm::dvec3(p));
    }
  EXPECT_NEAR(area(text) + area(bg), (hi.x - lo.x) * (hi.y - lo.y), 1e-4);
  for (const auto& p : text.positions) {
    EXPECT_NEAR(glm::dot(glm::dvec3(p) - o, f), 8.1, 1e-5);
    const glm::dvec3 q = glm::dvec3(p) - o;
    EXPECT_LT(std::abs(q.y), 8.1 * std::tan(c.yfov / 2));
    EXPECT_LT(std::abs(q.x), 8.1 * std::tan(c.yfov / 2) * c.aspect_ratio);
  }
}

// Thesis ch. 4 / ICASSP 2014 (docs/conventions.md): glass unicorn at depth 0, plexiglass sheet at
// 2.00 m, wall at 3.875 m. The camera cannot stand at depth 0: docs/scenes.md puts it 1.0 m
// in front of the figure, so along the centre ray the sheet and the wall are 2.00 m and
// 3.875 m beyond the figure's front face.
TEST(SeedScenes, UnicornPlexiWallReturnsAtSeedDepths) {
  const Scene s = load("unicorn-plexi-wall");
  ASSERT_TRUE(s.camera.has_value());
  const Camera& c = *s.camera;
  const auto hits = cast(s, cam_pos(c), cam_fwd(c));
  const int fig = mesh_index(s, "unicorn"), sheet = mesh_index(s, "plexiglass"), wall = mesh_index(s, "wall");
  ASSERT_EQ(hits.size(), 4u);  // figure front, figure back, sheet, wall
  EXPECT_EQ(hits[0].mesh, fig);
  EXPECT_EQ(hits[1].mesh, fig);
  EXPECT_EQ(hits[2].mesh, sheet);
  EXPECT_EQ(hits[3].mesh, wall);
  const double z0 = hits[0].t;
  EXPECT_NEAR(z0, 1.0, 1e-6);                // the documented camera offset
  EXPECT_NEAR(hits[2].t - z0, 2.00, 1e-5);   // seed: plexiglass at 2.00 m
  EXPECT_NEAR(hits[3].t - z0, 3.875, 1e-5);  // seed: wall at 3.875 m
  // Normal incidence on the figure's faces: the centre ray crosses the glass undeviated.
  EXPECT_NEAR(std::abs(glm::dot(hits[0].normal, cam_fwd(c))), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(glm::dot(hits[1].normal, cam_fwd(c))), 1.0, 1e-9);
  // The figure is a refractive solid: closed, outward-oriented mesh; KHR_materials_volume
  // thickness equal to the glass crossed by the centre ray; glass index (crown glass ~1.5).
  const Mesh& u = s.meshes[static_cast<size_t>(fig)];
  EXPECT_TRUE(closed_and_oriented(u));
  EXPECT_GT(volume(u), 0.0);
  const Material& glass = material_of(s, "unicorn");
  ASSERT_TRUE(glass.transmission.has_value());
  EXPECT_FALSE(glass.transmission->thin_walled);
  EXPECT_NEAR(glass.transmission->thickness, hits[1].t - hits[0].t, 1e-5);
  EXPECT_NEAR(glass.transmission->ior, 1.5, 0.05);
  // The plexiglass sheet is thin (no volume), PMMA n = 1.49 (Sultanova et al. 2009: 1.4905 at 589 nm).
  const Material& plexi = material_of(s, "plexiglass");
  ASSERT_TRUE(plexi.transmission.has_value());
  EXPECT_TRUE(plexi.transmission->thin_walled);
  EXPECT_NEAR(plexi.transmission->ior, 1.49, 0.01);
  // The figure fills part of the 31 x 31 view, not all of it: rays near the frame's corner
  // see only the sheet and the wall (K = 2 there).
  const auto corner = cast(s, cam_pos(c), cam_dir(c, -0.95, 0.95));  // top left, above the tail
  ASSERT_EQ(corner.size(), 2u);
  EXPECT_EQ(corner[0].mesh, sheet);
}

// Thesis ch. 4 second experiment (docs/conventions.md): K = 2, a diffusing sheet over a placard
// reading "Time of Flight" 2 m away (2 m behind the sheet, as the task states).
TEST(SeedScenes, DiffuserPlacardTwoMetresBehind) {
  const Scene s = load("diffuser-placard");
  ASSERT_TRUE(s.camera.has_value());
  const Camera& c = *s.camera;
  const int diffuser = mesh_index(s, "diffuser");
  for (double sx : {-0.9, 0.0, 0.6})
    for (double sy : {-0.9, 0.2, 0.9}) {
      const glm::dvec3 d = cam_dir(c, sx, sy);
      const auto hits = cast(s, cam_pos(c), d);
      ASSERT_EQ(hits.size(), 2u);  // K = 2 everywhere in the view
      EXPECT_EQ(hits[0].mesh, diffuser);
      const double depth = glm::dot(d, cam_fwd(c));
      EXPECT_NEAR((hits[1].t - hits[0].t) * depth, 2.0, 1e-5);
      EXPECT_NE(s.meshes[static_cast<size_t>(hits[1].mesh)].name.find("placard"), std::string::npos);
    }
  const Material& m = material_of(s, "diffuser");
  ASSERT_TRUE(m.diffuse_transmission.has_value());
  EXPECT_GT(m.diffuse_transmission->factor, 0.0f);
  EXPECT_LT(m.diffuse_transmission->factor, 1.0f);
  // Translucent: a clear thin-walled share (the placard's discrete return) beside the diffuse one.
  ASSERT_TRUE(m.transmission.has_value());
  EXPECT_TRUE(m.transmission->thin_walled);
  EXPECT_GT(m.transmission->factor, 0.0f);
  EXPECT_LT(m.transmission->factor, 1.0f);
  // "Time of Flight": 12 letters (T I M E O F F L I G H T) as separate dark blocks.
  const Mesh& text = s.meshes[static_cast<size_t>(mesh_index(s, "placard_text"))];
  EXPECT_EQ(components(text), 12);
  EXPECT_LT(material_of(s, "placard_text").base_color.x, material_of(s, "placard").base_color.x);
}

// Thesis ch. 5 (docs/conventions.md): Kinect ~1.5 m from a mannequin on a table, wall behind,
// acrylic sheet 15 cm in front of the camera; the table came out at 1.67 m.
TEST(SeedScenes, AcrylicMannequinSheetFifteenCentimetres) {
  const Scene s = load("acrylic-mannequin");
  ASSERT_TRUE(s.camera.has_value());
  const Camera& c = *s.camera;
  const glm::dvec3 o = cam_pos(c), f = cam_fwd(c);
  const int acrylic = mesh_index(s, "acrylic");
  // The sheet covers the whole view at 0.15 m along the axis, perpendicular to it.
  for (double sx : {-0.95, 0.0, 0.95})
    for (double sy : {-0.95, 0.0, 0.95}) {
      const glm::dvec3 d = cam_dir(c, sx, sy);
      const auto hits = cast(s, o, d);
      ASSERT_GE(hits.size(), 2u);
      EXPECT_EQ(hits[0].mesh, acrylic);
      EXPECT_NEAR(hits[0].t * glm::dot(d, f), 0.15, 1e-6);
      EXPECT_NEAR(std::abs(glm::dot(hits[0].normal, f)), 1.0, 1e-6);
    }
  const Material& a = material_of(s, "acrylic");
  ASSERT_TRUE(a.transmission.has_value());
  EXPECT_TRUE(a.transmission->thin_walled);
  EXPECT_NEAR(a.transmission->ior, 1.49, 0.01);  // PMMA, as the plexiglass test above
  // Bounding boxes of the mannequin and the table.
  auto bounds = [&](const char* name) {
    const Mesh& m = s.meshes[static_cast<size_t>(mesh_index(s, name))];
    glm::dvec3 lo(1e30), hi(-1e30);
    for (const auto& p : m.positions) {
      lo = glm::min(lo, glm::dvec3(p));
      hi = glm::max(hi, glm::dvec3(p));
    }
    return std::make_pair(lo, hi);
  };
  const auto [mlo, mhi] = bounds("mannequin");
  const auto [tlo, thi] = bounds("table");
  // The mannequin stands on the table top (within 2 mm, not through it) and is a figure
  // (taller than wide).
  EXPECT_GT(mlo.y, thi.y);
  EXPECT_LT(mlo.y - thi.y, 0.002);
  EXPECT_GT(mhi.y - mlo.y, mhi.x - mlo.x);
  // "About 1.5 m": the ray to the mannequin's centre hits it (through the sheet) 1.3-1.7 m away.
  const glm::dvec3 mc = (mlo + mhi) * 0.5;
  const auto to_m = cast(s, o, glm::normalize(mc - o));
  ASSERT_GE(to_m.size(), 2u);
  EXPECT_EQ(to_m[1].mesh, mesh_index(s, "mannequin"));
  EXPECT_GT(to_m[1].t, 1.3);
  EXPECT_LT(to_m[1].t, 1.7);
  // The table top's centre is 1.67 m away within 5 cm (the thesis's estimate), and in view.
  const glm::dvec3 top((tlo.x + thi.x) / 2, thi.y, (tlo.z + thi.z) / 2);
  EXPECT_NEAR(glm::distance(top, o), 1.67, 0.05);
  const glm::dvec3 q = glm::dvec3(glm::inverse(c.camera_to_world) * glm::dvec4(top, 1.0));
  EXPECT_LT(std::abs(q.y), -q.z * std::tan(c.yfov / 2));
  // The wall is behind the mannequin: the ray past its head ends on the wall, farther away.
  const auto past = cast(s, o, glm::normalize(glm::dvec3(mc.x, mhi.y + 0.1, mc.z) - o));
  ASSERT_GE(past.size(), 2u);
  EXPECT_EQ(past.back().mesh, mesh_index(s, "wall"));
  EXPECT_GT(past.back().t, to_m[1].t + 0.3);
}

// Thesis ch. 6 (docs/conventions.md): glass slide with CdSe-CdS quantum dots, tau = 32 ns, before a
// wall; the lifetime comes from TOF_materials_fluorescence (docs/materials.md, docs/scenes.md).
TEST(SeedScenes, QuantumDotSlideFluorescentBeforeWall) {
  const Scene s = load("quantum-dot-slide");
  ASSERT_TRUE(s.camera.has_value());
  const Camera& c = *s.camera;
  const int slide = mesh_index(s, "slide"), wall = mesh_index(s, "wall");
  const auto centre = cast(s, cam_pos(c), cam_fwd(c));
  ASSERT_GE(centre.size(), 3u);  // slide front, slide back, wall
  EXPECT_EQ(centre.front().mesh, slide);
  EXPECT_EQ(centre.back().mesh, wall);
  EXPECT_GT(centre.back().t, centre.front().t);
  const auto beside = cast(s, cam_pos(c), cam_dir(c, 0.0, 0.9));  // above the slide
  ASSERT_EQ(beside.size(), 1u);
  EXPECT_EQ(beside[0].mesh, wall);
  EXPECT_TRUE(closed_and_oriented(s.meshes[static_cast<size_t>(slide)]));
  // Microscope slide 75 x 25 mm (ISO 8037-1).
  glm::dvec3 lo(1e30), hi(-1e30);
  for (const auto& p : s.meshes[static_cast<size_t>(slide)].positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  EXPECT_NEAR(hi.x - lo.x, 0.075, 1e-6);
  EXPECT_NEAR(hi.y - lo.y, 0.025, 1e-6);
  EXPECT_TRUE(has_extension(material_of(s, "slide"), "TOF_materials_fluorescence"));
  const json doc = read_json(scenes_dir() + "quantum-dot-slide.gltf");
  const json fl = json_material(doc, "slide").at("extensions").at("TOF_materials_fluorescence");
  EXPECT_DOUBLE_EQ(fl.at("lifetime_s").get<double>(), 32e-9);  // thesis ch. 6.5
  const double qy = fl.at("quantum_yield").get<double>();
  EXPECT_GT(qy, 0.0);
  EXPECT_LE(qy, 1.0);
  EXPECT_EQ(fl.size(), 2u);  // only the documented keys
  const auto used = string_list(doc, "extensionsUsed");
  EXPECT_NE(std::find(used.begin(), used.end(), "TOF_materials_fluorescence"), used.end());
  EXPECT_FALSE(has_extension(material_of(s, "wall"), "TOF_materials_fluorescence"));
}

// Cornell box (Cornell Program of Computer Graphics data: 555 x 548.8 x 559.2 mm, red left
// wall, green right wall, two white blocks), open front, camera on the axis outside.
TEST(SeedScenes, CornellCornerDiffuseBox) {
  const Scene s = load("cornell-corner");
  ASSERT_TRUE(s.camera.has_value());
  const Camera& c = *s.camera;
  EXPECT_NEAR(s.bounds.hi.x - s.bounds.lo.x, 0.555, 1e-3);
  EXPECT_NEAR(s.bounds.hi.y - s.bounds.lo.y, 0.5488, 1e-3);
  EXPECT_NEAR(s.bounds.hi.z - s.bounds.lo.z, 0.5592, 1e-3);
  for (const auto& m : s.materials) {
    EXPECT_EQ(m.metallic, 0.0f);  // all diffuse
    EXPECT_FALSE(m.transmission.has_value());
  }
  const glm::vec3 red = material_of(s, "left_wall").base_color, green = material_of(s, "right_wall").base_color;
  EXPECT_GT(red.x, 3 * red.y);
  EXPECT_GT(green.y, 2 * green.x);
  // Left wall on the image's left: a ray to the left of centre ends on it.
  const glm::dvec3 o = cam_pos(c);
  const auto left = cast(s, o, cam_dir(c, -0.9, 0.3));
  ASSERT_FALSE(left.empty());
  EXPECT_EQ(left[0].mesh, mesh_index(s, "left_wall"));
  const auto right = cast(s, o, cam_dir(c, 0.9, 0.3));
  ASSERT_FALSE(right.empty());
  EXPECT_EQ(right[0].mesh, mesh_index(s, "right_wall"));
  // Centre ray above the blocks: the back wall, 0.5592 m behind the open front.
  const auto back = cast(s, o, cam_dir(c, 0.0, 0.4));
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back[0].mesh, mesh_index(s, "back_wall"));
  // Both blocks are closed, outward, inside the box, and rest 0-2 mm above the floor.
  for (const char* name : {"short_block", "tall_block"}) {
    const Mesh& m = s.meshes[static_cast<size_t>(mesh_index(s, name))];
    EXPECT_TRUE(closed_and_oriented(m)) << name;
    EXPECT_GT(volume(m), 0.0) << name;
    float ymin = 1e30f;
    for (const auto& p : m.positions) {
      ymin = std::min(ymin, p.y);
      EXPECT_GT(p.x, s.bounds.lo.x);
      EXPECT_LT(p.x, s.bounds.hi.x);
      EXPECT_GT(p.z, s.bounds.lo.z);
      EXPECT_LT(p.z, s.bounds.hi.z);
    }
    EXPECT_GT(ymin, s.bounds.lo.y);
    EXPECT_LT(ymin, s.bounds.lo.y + 0.002);
  }
}

// A closed wax slab with the project's subsurface extension and wax's refractive index.
TEST(SeedScenes, WaxSlabClosedWithSubsurface) {
  const Scene s = load("wax-slab");
  ASSERT_TRUE(s.camera.has_value());
  const int slab = mesh_index(s, "slab");
  const Mesh& m = s.meshes[static_cast<size_t>(slab)];
  EXPECT_TRUE(closed_and_oriented(m));
  EXPECT_GT(volume(m), 0.0);
  const auto hits = cast(s, cam_pos(*s.camera), cam_fwd(*s.camera));
  ASSERT_GE(hits.size(), 2u);
  EXPECT_EQ(hits[0].mesh, slab);
  const Material& wax = material_of(s, "slab");
  EXPECT_TRUE(has_extension(wax, "TOF_materials_subsurface"));
  EXPECT_TRUE(has_extension(wax, "KHR_materials_ior"));
  const json doc = read_json(scenes_dir() + "wax-slab.gltf");
  const json mat = json_material(doc, "slab");
  const json ss = mat.at("extensions").at("TOF_materials_subsurface");
  EXPECT_EQ(ss.size(), 3u);  // sigma_s_per_m, sigma_a_per_m, g
  EXPECT_GT(ss.at("sigma_s_per_m").get<double>(), 0.0);
  EXPECT_GT(ss.at("sigma_a_per_m").get<double>(), 0.0);
  // Scattering-dominated (wax is translucent, not dark): albedo above 0.9.
  EXPECT_GT(ss.at("sigma_s_per_m").get<double>(), 9.0 * ss.at("sigma_a_per_m").get<double>());
  const double g = ss.at("g").get<double>();
  EXPECT_GT(g, -1.0);
  EXPECT_LT(g, 1.0);
  EXPECT_NEAR(mat.at("extensions").at("KHR_materials_ior").at("ior").get<double>(), 1.44, 0.02);  // paraffin
  const auto used = string_list(doc, "extensionsUsed");
  EXPECT_NE(std::find(used.begin(), used.end(), "TOF_materials_subsurface"), used.end());
  EXPECT_NE(std::find(used.begin(), used.end(), "KHR_materials_ior"), used.end());
}

}  // namespace
}  // namespace tof::scene::test
