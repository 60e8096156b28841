#include "tof/solvers/types.h"

#include <array>
#include <cmath>
#include <utility>

namespace tof::solvers {

namespace {
constexpr std::array<std::pair<Method, std::string_view>, 8> kMethods = {{
    {Method::FourBucket, "four-bucket"},
    {Method::Prony, "prony"},
    {Method::MPencil, "mpencil"},
    {Method::Esprit, "esprit"},
    {Method::Cadzow, "cadzow"},
    {Method::Omp, "omp"},
    {Method::Lasso, "lasso"},
    {Method::Nls, "nls"},
}};
constexpr std::array<std::pair<OrderCriterion, std::string_view>, 3> kCriteria = {{
    {OrderCriterion::Mdl, "mdl"},
    {OrderCriterion::Aic, "aic"},
    {OrderCriterion::Threshold, "threshold"},
}};
}  // namespace

std::string_view status_name(Status s) {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::KUncertain: return "k-uncertain";
    case Status::IllConditioned: return "ill-conditioned";
    case Status::BelowNoiseFloor: return "below-noise-floor";
    case Status::InvalidInput: return "invalid-input";
  }
  return "unknown";
}

std::string_view status_meaning(Status s) {
  switch (s) {
    case Status::Ok: return "solved";
    case Status::KUncertain:
      return "the number of returns is doubtful (auto-K at its limit, or a return weaker than the noise)";
    case Status::IllConditioned:
      return "returns not resolved (condition number above max_condition, or the decomposition failed)";
    case Status::BelowNoiseFloor: return "no return above the noise (all-zero data or energy at the noise level)";
    case Status::InvalidInput: return "non-finite data or a pixel marked unusable";
  }
  return "unknown";
}

std::string_view method_name(Method m) {
  for (const auto& [k, v] : kMethods)
    if (k == m) return v;
  return "unknown";
}

std::optional<Method> parse_method(std::string_view name) {
  for (const auto& [k, v] : kMethods)
    if (v == name) return k;
  return std::nullopt;
}

std::string method_names() {
  std::string s;
  for (const auto& [k, v] : kMethods) {
    if (!s.empty()) s += ", ";
    s += v;
  }
  return s;
}

std::string_view criterion_name(OrderCriterion c) {
  for (const auto& [k, v] : kCriteria)
    if (k == c) return v;
  return "unknown";
}

std::optional<OrderCriterion> parse_criterion(std::string_view name) {
  for (const auto& [k, v] : kCriteria)
    if (v == name) return k;
  return std::nullopt;
}

std::string validate(const SolverSettings& s) {
  auto finite = [](double v) { return std::isfinite(v); };
  if (method_name(s.method) == "unknown") return "method: unknown value; valid: " + method_names();
  if (!s.auto_K && (s.K < 1 || s.K > 64)) return "K: expected 1..64, got " + std::to_string(s.K);
  if (s.K_max < 1 || s.K_max > 64) return "K_max: expected 1..64, got " + std::to_string(s.K_max);
  if (s.method == Method::FourBucket && (s.auto_K || s.K != 1)) return "K: four-bucket estimates exactly one return";
  if (s.criterion == OrderCriterion::Threshold && s.auto_K && !(s.noise_sigma > 0))
    return "criterion: threshold needs noise_sigma > 0";
  if (!finite(s.threshold_factor) || !(s.threshold_factor >= 0)) return "threshold_factor: expected >= 0";
  if (s.oversampling < 1 || s.oversampling > 1000)
    return "oversampling: expected 1..1000, got " + std::to_string(s.oversampling);
  if (!finite(s.lasso_lambda)) return "lasso_lambda: expected a finite number (<= 0 for automatic)";
  if (s.max_iterations < 1) return "max_iterations: expected >= 1, got " + std::to_string(s.max_iterations);
  if (!finite(s.tolerance) || !(s.tolerance > 0) || s.tolerance >= 1) return "tolerance: expected in (0, 1)";
  if (!finite(s.noise_sigma)) return "noise_sigma: expected a finite number (< 0 for unknown)";
  if (!finite(s.range_min) || s.range_min < 0) return "range_min: expected >= 0 metres";
  if (!finite(s.range_max) || (s.range_max >= 0 && !(s.range_max > s.range_min)))
    return "range_max: expected > range_min (or < 0 for the unambiguous range)";
  if (!finite(s.max_condition) || !(s.max_condition > 1)) return "max_condition: expected > 1";
  return {};
}

}  // namespace tof::solvers
