// `tof eval DIR`: range error of a render folder against its ground truth.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tof::app {

struct ErrorStats {
  std::size_t pixels = 0;
  double mean = 0, rmse = 0, median_abs = 0, p95_abs = 0, max_abs = 0;  // metres
};

// Error statistics of est - gt over the pixels where valid; each error is wrapped to
// [-U/2, U/2) with U the unambiguous range (U <= 0: no wrapping).
ErrorStats error_stats(const std::vector<float>& est, const std::vector<float>& gt, const std::vector<bool>& valid,
                       double unambiguous);

// The one first-return score of `tof solve` (its summary and solve.json) and `tof eval`
// (return 0 of a solve folder): over pixels with a surface (range_gt > 0) and at least one
// return (k >= 1), the error ranges[p K] - range_gt[p] of the float32 estimate as written to
// ranges.npy (H,W,K), unwrapped. `why_none` says why no pixel was scored when pixels == 0.
struct FirstReturnScore {
  ErrorStats stats;
  std::size_t surface_pixels = 0;  // range_gt > 0
  std::string why_none;
};
inline bool first_return_scored(float range_gt, unsigned k) { return range_gt > 0 && k >= 1; }
FirstReturnScore score_first_return(const std::vector<float>& ranges, const std::vector<std::uint8_t>& k, std::size_t K,
                                    const std::vector<float>& range_gt);

struct FrequencyEval {
  double frequency_hz = 0;
  double unambiguous_m = 0;
  ErrorStats camera;  // four-bucket range of the frames (total light: what the camera measures)
  ErrorStats direct;  // the same estimator on the direct channel's phasor alone (no multipath)
};

struct EvalReport {
  std::string dir;
  int width = 0, height = 0;
  std::size_t gt_pixels = 0;
  std::vector<FrequencyEval> frequencies;
};

// Reads meta.json, range_est.npy, range_gt.npy and phasors.npy from `dir`. Throws
// std::runtime_error naming the file when one is missing or inconsistent.
EvalReport evaluate_range(const std::string& dir);

std::string format_table(const EvalReport& r);

// Writes eval.json and eval.csv into the folder (atomically).
void write_eval(const EvalReport& r);

}  // namespace tof::app
