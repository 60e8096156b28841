// tof._core: the C++ side of the Python module (python/tof/__init__.py holds the documented
// API). Every function here calls the code behind the `tof` command line, so a Python run and
// a CLI run with the same options give the same bytes: render -> the render job of `tof render`,
// solve -> the solvers' front door, solve_job -> `tof solve`, evaluate -> `tof eval`. C++
// exceptions become Python exceptions with the same located messages (std::invalid_argument ->
// ValueError, std::runtime_error -> RuntimeError).
#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <complex>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "tof/measurement.h"
#include "tof/solvers/front_door.h"
#include "tools/app/cli_options.h"
#include "tools/app/eval_solve.h"
#include "tools/app/render_job.h"
#include "tools/app/solve_job.h"
#include "tools/io/measurement_io.h"

namespace py = pybind11;
using namespace tof;

namespace {

// A numpy array that owns `v` (moved into a capsule, no copy) with `shape`.
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& v, const std::vector<py::ssize_t>& shape) {
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), free_when_done);
}

// Options of a dict, each taken once: get() marks a key used, finish() refuses the rest with the
// names the function knows (a typo must not be silently ignored).
class Options {
 public:
  Options(const py::dict& d, std::string what) : d_(d), what_(std::move(what)) {}
  template <class T>
  bool get(const char* key, T& out) {
    known_.insert(key);
    if (!d_.contains(key) || d_[key].is_none()) return false;
    try {
      out = d_[key].cast<T>();
    } catch (const py::cast_error&) {
      throw std::invalid_argument(what_ + ": option '" + key + "' has the wrong type (" +
                                  std::string(py::str(py::type::of(d_[key]))) + ")");
    }
    return true;
  }
  void finish() const {
    for (auto item : d_) {
      const std::string k = py::str(item.first);
      if (!known_.count(k)) {
        std::string names;
        for (const std::string& n : known_) names += (names.empty() ? "" : ", ") + n;
        throw std::invalid_argument(what_ + ": unknown option '" + k + "' (known: " + names + ")");
      }
    }
  }

 private:
  py::dict d_;
  std::string what_;
  std::set<std::string> known_;
};

// `tof render SCENE --out OUT` with the options of the dict (names of app::RenderOptions, the CLI's
// options with '_' for '-'); returns the output folder.
std::string render_scene(const std::string& scene, const std::string& out, const py::dict& options) {
  app::RenderOptions o;
  o.scene = scene;
  o.out = out;
  Options f(options, "tof.render");
  f.get("rig", o.rig);
  std::optional<int> i;
  if (f.get("width", i)) o.width = i;
  if (f.get("height", i)) o.height = i;
  if (f.get("spp", i)) o.spp = i;
  if (f.get("threads", i)) o.threads = i;
  if (f.get("max_bounces", i)) o.max_bounces = i;
  if (f.get("phase_steps", i)) o.phase_steps = i;
  if (f.get("bins", i)) o.bins = i;
  std::uint64_t seed = 1;
  if (f.get("seed", seed)) o.seed_text = std::to_string(seed);
  f.get("sampler", o.sampler);
  f.get("frequencies", o.frequencies);
  f.get("transient", o.transient);
  f.get("transient_format", o.transient_format);
  f.get("t_start", o.t_start);
  f.get("bin_width", o.bin_width);
  f.get("camera_position", o.camera_position);
  f.get("camera_target", o.camera_target);
  double yfov = 0;
  if (f.get("yfov", yfov)) o.yfov = yfov;
  f.get("baseline", o.baseline);
  bool exr = false;
  f.get("exr", exr);
  f.finish();
  o.no_exr = !exr;
  app::RenderJob job = app::make_render_job(o);
  app::run_render_job(job, {});
  return out;
}

// tof::Measurement <-> the dict python/tof/__init__.py's Measurement holds.
py::dict measurement_to_dict(Measurement m) {
  py::dict d;
  d["kind"] = kind_name(m.kind);
  d["source"] = m.source;
  const std::vector<py::ssize_t> shape{m.H, m.W, m.S};
  if (m.kind == MeasurementKind::Phasor)
    d["values"] = to_numpy(std::move(m.phasors), shape);
  else
    d["values"] = to_numpy(std::move(m.samples), shape);
  d["frequencies_hz"] = m.frequencies_hz;
  d["period_s"] = m.period_s;
  d["sample_period_s"] = m.sample_period_s;
  d["phi_hat"] = m.phi_hat;
  d["offset"] = m.offset;
  d["t0_s"] = m.t0_s;
  d["dt_s"] = m.dt_s;
  d["psf_sigma_s"] = m.psf_sigma_s;
  d["noise_sigma"] = m.noise_sigma;
  d["noise_sigma_map"] = m.noise_sigma_map.empty() ? py::object(py::none())
                                                   : py::object(to_numpy(std::move(m.noise_sigma_map), {m.H, m.W}));
  d["invalid"] = m.invalid.empty() ? py::object(py::none()) : py::object(to_numpy(std::move(m.invalid), {m.H, m.W}));
  d["range_gt"] = m.range_gt ? py::object(to_numpy(std::move(*m.range_gt), {m.H, m.W})) : py::object(py::none());
  d["units"] = m.units;
  return d;
}

template <class T>
std::vector<T> flat(const py::handle& a, std::size_t n, const char* what) {
  const auto arr = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!arr) throw std::invalid_argument(std::string("tof.Measurement: ") + what + ": expected an array");
  if (static_cast<std::size_t>(arr.size()) != n)
    throw std::invalid_argument(std::string("tof.Measurement: ") + what + ": expected " + std::to_string(n) +
                                " values, got " + std::to_string(arr.size()));
  return std::vector<T>(arr.data(), arr.data() + n);
}

Measurement measurement_from_dict(const py::dict& d) {
  Measurement m;
  const std::string kind = d["kind"].cast<std::string>();
  if (kind == "phasor")
    m.kind = MeasurementKind::Phasor;
  else if (kind == "correlation")
    m.kind = MeasurementKind::Correlation;
  else if (kind == "time-series")
    m.kind = MeasurementKind::TimeSeries;
  else
    throw std::invalid_argument("tof.Measurement: kind: expected phasor, correlation or time-series, got '" + kind +
                                "'");
  m.source = d["source"].cast<std::string>();
  const auto values = py::array::ensure(d["values"]);
  if (!values || values.ndim() != 3)
    throw std::invalid_argument("tof.Measurement: values: expected a 3-d array (H, W, S)");
  m.H = static_cast<int>(values.shape(0));
  m.W = static_cast<int>(values.shape(1));
  m.S = static_cast<int>(values.shape(2));
  const std::size_t n = static_cast<std::size_t>(values.size());
  if (m.kind == MeasurementKind::Phasor)
    m.phasors = flat<std::complex<float>>(values, n, "values");
  else
    m.samples = flat<float>(values, n, "values");
  m.frequencies_hz = d["frequencies_hz"].cast<std::vector<double>>();
  m.period_s = d["period_s"].cast<double>();
  m.sample_period_s = d["sample_period_s"].cast<double>();
  m.phi_hat = d["phi_hat"].cast<std::vector<std::complex<double>>>();
  m.offset = d["offset"].cast<bool>();
  m.t0_s = d["t0_s"].cast<double>();
  m.dt_s = d["dt_s"].cast<double>();
  m.psf_sigma_s = d["psf_sigma_s"].cast<double>();
  m.noise_sigma = d["noise_sigma"].cast<double>();
  const std::size_t P = static_cast<std::size_t>(m.H) * m.W;
  if (!d["noise_sigma_map"].is_none()) m.noise_sigma_map = flat<float>(d["noise_sigma_map"], P, "noise_sigma_map");
  if (!d["invalid"].is_none()) m.invalid = flat<std::uint8_t>(d["invalid"], P, "invalid");
  if (!d["range_gt"].is_none()) m.range_gt = flat<float>(d["range_gt"], P, "range_gt");
  m.units = d["units"].cast<std::string>();
  return m;
}

// The solve options of the dict: method, K ("auto" or an int), criterion and the names of
// `tof solve`'s options with '_' for '-'.
app::SolveJob solve_options(const py::dict& options) {
  app::SolveJob j;
  solvers::SolverSettings& s = j.settings;
  Options f(options, "tof.solve");
  f.get("method", j.method);
  f.get("subspace", j.subspace);
  std::string K = "1", criterion = "mdl";
  py::object k_obj;
  if (f.get("K", k_obj)) K = py::isinstance<py::str>(k_obj) ? k_obj.cast<std::string>() : std::string(py::str(k_obj));
  f.get("criterion", criterion);
  f.get("K_max", s.K_max);
  f.get("sigma", s.noise_sigma);
  f.get("lambda_", s.lasso_lambda);
  f.get("oversampling", s.oversampling);
  f.get("range_min", s.range_min);
  f.get("range_max", s.range_max);
  f.get("max_iterations", s.max_iterations);
  f.get("rho", j.fli_rho);
  f.get("tau_min", j.fli_tau_min);
  f.get("tau_max", j.fli_tau_max);
  f.get("unwrap", j.unwrap);
  bool no_subsurface = false;
  if (f.get("no_subsurface", no_subsurface)) j.transient_subsurface = !no_subsurface;
  f.get("threads", j.threads);
  f.get("code", j.code_file);
  f.finish();
  app::set_K_and_criterion(j, K, criterion);
  return j;
}

// solvers::solve on the measurement; the Solution's arrays as numpy (H, W[, K_max]).
py::dict solve_measurement(const py::dict& md, const py::dict& options) {
  Measurement m = measurement_from_dict(md);
  const app::SolveJob job = solve_options(options);
  if (!job.code_file.empty()) io::apply_code_file(m, job.code_file);
  solvers::Solution s = solvers::solve(m, job);
  if (!s.ok()) throw std::invalid_argument(s.message);
  const py::ssize_t H = s.H, W = s.W, K = s.K_max;
  py::dict d;
  d["method"] = job.method;
  d["K_max"] = s.K_max;
  d["ranges"] = to_numpy(std::move(s.ranges), {H, W, K});
  d["amplitudes"] = to_numpy(std::move(s.amplitudes), {H, W, K});
  d["k"] = to_numpy(std::move(s.k), {H, W});
  std::vector<std::uint8_t> status(s.status.size());
  std::vector<std::string> reasons(s.status.size());
  for (std::size_t i = 0; i < s.status.size(); ++i) {
    status[i] = static_cast<std::uint8_t>(s.status[i]);
    reasons[i] = s.reason[i] ? std::string(s.reason[i]) : std::string(solvers::status_meaning(s.status[i]));
  }
  d["status"] = to_numpy(std::move(status), {H, W});
  d["reasons"] = reasons;
  d["return_status"] = to_numpy(std::move(s.return_status), {H, W, K});
  d["residual"] = to_numpy(std::move(s.residual), {H, W});
  d["condition"] = to_numpy(std::move(s.condition), {H, W});
  d["return_range"] = std::pair<double, double>(s.return_range_lo, s.return_range_hi);
  d["return_sigma_source"] = s.return_sigma_source;
  py::dict extras;
  for (solvers::NamedArray& a : s.extras) {
    std::vector<py::ssize_t> shape(a.shape.begin(), a.shape.end());
    extras[py::str(a.name)] = to_numpy(std::move(a.data), shape);
  }
  d["extras"] = extras;
  return d;
}

// `tof solve INPUT --out OUT` with the options; the summary `tof solve` prints.
std::string solve_job(const std::string& input, const std::string& out, const py::dict& options) {
  app::SolveJob job = solve_options(options);
  job.input = input;
  job.out_dir = out;
  return app::format_summary(job, app::run_solve_job(job));
}

// `tof eval EST TRUTH`: writes eval.json, eval.csv and the layer arrays into est_dir; returns the
// table it prints.
std::string evaluate(const std::string& est_dir, const std::string& truth_dir, std::optional<double> sigma,
                     double tolerance, bool merge) {
  const app::SolveEvalReport r = app::evaluate_solve(est_dir, truth_dir, sigma, tolerance, merge);
  app::write_eval(r);
  return app::format_table(r);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "C++ core of the tof module (use the functions of `tof`, documented there)";
  m.def("render", &render_scene, py::arg("scene"), py::arg("out"), py::arg("options"));
  m.def("read_measurement", [](const std::string& path) { return measurement_to_dict(io::read_measurements(path)); });
  m.def("solve", &solve_measurement, py::arg("measurement"), py::arg("options"));
  m.def("solve_job", &solve_job, py::arg("input"), py::arg("out"), py::arg("options"));
  m.def("evaluate", &evaluate, py::arg("est_dir"), py::arg("truth_dir"), py::arg("sigma"), py::arg("tolerance"),
        py::arg("merge"));
  m.def("methods", [] {
    std::vector<std::string> names;
    for (const auto& mi : solvers::methods()) names.emplace_back(mi.name);
    return names;
  });
  m.attr("default_tolerance_m") = app::kDefaultToleranceFloor;
}
