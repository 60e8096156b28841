// Renders and solves through the installed simulator (tof::sim, tof::camera) and solvers: a
// grey plane 3 m in front of a camera with the source at its centre. Every path of the centre
// pixel then has length 2 x 3 m within the pixel's footprint, so the one-frequency four-bucket
// range of the capture (camera::capture's estimate) and the front door's four-bucket solve of
// its Measurement are 3 m to 1 mm. Exit 0 when both are, else 1 with what they gave.
#include <cmath>
#include <cstdio>

#include "camera/capture.h"
#include "sim/scene/scene.h"
#include "tof/solvers/front_door.h"

int main() {
  tof::scene::Scene s;
  tof::scene::Material grey;
  grey.base_color = glm::vec3(0.5f);
  s.materials.push_back(grey);
  tof::scene::Mesh m;
  m.positions = {{-5, -5, -3}, {5, -5, -3}, {5, 5, -3}, {-5, 5, -3}};  // z = -3, facing +z
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.material = 0;
  s.meshes.push_back(m);
  tof::scene::compute_bounds(s);

  tof::camera::Rig rig;
  rig.width = 9;
  rig.height = 7;
  rig.frequencies_hz = {20e6};
  rig.render.spp = 4;
  tof::camera::CameraSpec cam;  // at the origin looking along -z
  cam.yfov_deg = 1.0;
  rig.camera = cam;
  rig.emitter.baseline_m = glm::dvec3(0.0);
  tof::camera::CaptureOptions o;
  o.threads = 1;
  const tof::camera::Capture c = tof::camera::capture(s, rig, o);
  const std::size_t centre = 3 * 9 + 4;
  const double est = c.estimates.range.at(centre), gt = c.render.gt.range.at(centre);

  tof::solvers::SolveOptions so;
  so.method = "four-bucket";
  const tof::solvers::Solution sol = tof::solvers::solve(c.measurement, so);
  const double solved = sol.ok() ? sol.ranges.at(centre * sol.K_max) : -1;
  if (std::abs(est - 3.0) > 1e-3 || std::abs(gt - 3.0) > 1e-3 || std::abs(solved - 3.0) > 1e-3) {
    std::printf("sim consumer: expected 3 m, got estimate %.6f, ground truth %.6f, solve %.6f (%s)\n", est, gt, solved,
                sol.message.c_str());
    return 1;
  }
  std::printf(
      "sim consumer: rendered and solved %.6f m (ground truth %.6f m) with the installed tof::sim + tof::camera\n",
      solved, gt);
  return 0;
}
