#include "sim/sensor/sensor_json.h"

#include <cmath>

#include "sim/sensor/measure.h"
#include "tof/json_fields.h"

namespace tof::sensor {
namespace {

using tof::json::Fields;

const std::vector<std::pair<const char*, CodeKind>> kKinds{
    {"sinusoid", CodeKind::Sinusoid}, {"square", CodeKind::Square}, {"chips", CodeKind::Chips}};
const std::vector<std::pair<const char*, SensorMode>> kModes{
    {"lockin", SensorMode::LockIn}, {"coded", SensorMode::Coded}, {"impulse", SensorMode::Impulse}};
const std::vector<std::pair<const char*, MeasureRoute>> kRoutes{{"phasors", MeasureRoute::Phasors},
                                                                {"histogram", MeasureRoute::Histogram}};
const std::vector<std::pair<const char*, AmbientPreset>> kAmbient{{"none", AmbientPreset::None},
                                                                  {"indoor", AmbientPreset::Indoor},
                                                                  {"sunlight", AmbientPreset::Sunlight},
                                                                  {"custom", AmbientPreset::Custom}};
const std::vector<std::pair<const char*, LfsrForm>> kForms{{"fibonacci", LfsrForm::Fibonacci},
                                                           {"galois", LfsrForm::Galois}};

template <class E>
const char* name_of(const std::vector<std::pair<const char*, E>>& names, E e) {
  for (const auto& [n, v] : names)
    if (v == e) return n;
  return "?";
}

auto positive = [](double v) { return v > 0; };
auto non_negative = [](double v) { return v >= 0; };
auto unit = [](double v) { return v >= 0 && v <= 1; };

CodeSpec code_from(Fields f) {
  CodeSpec c;
  f.get_enum("kind", c.kind, kKinds);
  f.get_checked(
      "duty", c.duty, [](double v) { return v > 0 && v < 1; }, "a duty cycle in (0, 1)");
  f.get("chips", c.chips);
  if (auto l = f.object("lfsr")) {
    l->get_int("degree", c.lfsr_degree, 2);
    if (c.lfsr_degree > kMaxLfsrDegree)
      l->fail("degree", "expected an integer in 2.." + std::to_string(kMaxLfsrDegree) + " (a code of at most " +
                            std::to_string(kMaxChips) + " chips), got " + std::to_string(c.lfsr_degree));
    l->get("polynomial", c.lfsr_polynomial);
    long long init = c.lfsr_initial_state;
    if (l->get("initial_state", init) && (init < 1 || init > 0xFFFFFFFFll))
      l->fail("initial_state", "expected 1..2^32-1");
    c.lfsr_initial_state = static_cast<std::uint32_t>(init);
    l->get_enum("form", c.lfsr_form, kForms);
    l->finish();
    if (c.lfsr_degree == 0) l->fail("degree", "required field is missing");
  }
  f.get_checked("chip_rate_hz", c.chip_rate_hz, positive, "a positive chip rate");
  f.get_checked("frequency_hz", c.frequency_hz, positive, "a positive frequency");
  f.get("low", c.low);
  f.get("high", c.high);
  f.finish();
  if (c.kind == CodeKind::Chips) {
    if (c.chips.empty() && c.lfsr_degree == 0) f.fail("chips", "kind chips needs \"chips\" or \"lfsr\"");
    if (!c.chips.empty()) {
      if (c.chips.size() > static_cast<std::size_t>(kMaxChips))
        f.fail("chips",
               "expected at most " + std::to_string(kMaxChips) + " chips, got " + std::to_string(c.chips.size()));
      try {
        chips_from_string(c.chips);
      } catch (const std::invalid_argument& e) {
        f.fail("chips", e.what());
      }
    }
    if (!(c.chip_rate_hz > 0)) f.fail("chip_rate_hz", "required for kind chips");
  }
  return c;
}

nlohmann::json code_to(const CodeSpec& c) {
  nlohmann::json j{{"kind", name_of(kKinds, c.kind)}, {"low", c.low}, {"high", c.high}};
  if (c.kind == CodeKind::Square) j["duty"] = c.duty;
  if (c.kind == CodeKind::Chips) {
    if (c.lfsr_degree > 0)
      j["lfsr"] = {{"degree", c.lfsr_degree},
                   {"polynomial", c.lfsr_polynomial},
                   {"initial_state", c.lfsr_initial_state},
                   {"form", name_of(kForms, c.lfsr_form)}};
    else
      j["chips"] = c.chips;
    j["chip_rate_hz"] = c.chip_rate_hz;
  } else if (c.frequency_hz > 0) {
    j["frequency_hz"] = c.frequency_hz;
  }
  return j;
}

Response response_from(Fields f) {
  Response r;
  double tr = 0;
  const bool bw = f.get_checked("bandwidth_hz", r.bandwidth_hz, non_negative, "a bandwidth >= 0 (0 = ideal)");
  if (f.get_checked("rise_time_s", tr, positive, "a positive 10-90 % rise time")) {
    if (bw) f.fail("rise_time_s", "give bandwidth_hz or rise_time_s, not both");
    r = response_from_rise_time(tr);
  }
  f.finish();
  return r;
}

}  // namespace

SensorSettings sensor_settings_from_json(const nlohmann::json& j, const std::string& file, const std::string& ptr) {
  Fields f(j, file, ptr);
  SensorSettings s;
  f.get_checked(
      "wavelength_m", s.wavelength_m, [](double v) { return v > 0 && v < 1e-4; }, "a wavelength in (0, 1e-4) m");
  f.get_checked(
      "pixel_pitch_m", s.pixel_pitch_m, [](double v) { return v > 0 && v < 1e-2; }, "a pitch in (0, 1e-2) m");
  f.get_checked(
      "fill_factor", s.fill_factor, [](double v) { return v > 0 && v <= 1; }, "a value in (0, 1]");
  f.get_checked(
      "quantum_efficiency", s.quantum_efficiency, [](double v) { return v > 0 && v <= 1; }, "a value in (0, 1]");
  f.get_checked(
      "full_well_e", s.full_well_e, [](double v) { return v > 0 && v <= kMaxElectrons; },
      "a number of electrons in (0, 1e12]");
  f.get_checked("modulation_contrast", s.modulation_contrast, unit, "a value in [0, 1]");
  f.get_checked("exposure_s", s.exposure_s, positive, "a positive exposure");
  f.get("auto_exposure", s.auto_exposure);
  f.get_checked(
      "auto_exposure_fill", s.auto_exposure_fill, [](double v) { return v > 0 && v <= 1; },
      "a fraction of the full well in (0, 1]");
  f.get_checked(
      "read_noise_e", s.read_noise_e, [](double v) { return v >= 0 && v <= kMaxElectrons; },
      "a number of electrons in [0, 1e12]");
  f.get_checked("dark_current_e_per_s", s.dark_current_e_per_s, non_negative, "a number >= 0");
  f.get_checked("f_number", s.f_number, positive, "a positive f-number");
  f.get_checked("focal_length_m", s.focal_length_m, non_negative, "a number >= 0 (0 = no cos^4 falloff)");
  f.get_checked("emitter_power_w", s.emitter_power_w, non_negative, "a number >= 0 (0 = rendered intensity)");
  f.get_checked(
      "beam_solid_angle_sr", s.beam_solid_angle_sr, [](double v) { return v > 0 && v <= 4 * 3.14159265358979; },
      "a solid angle in (0, 4 pi]");
  f.get_enum("ambient", s.ambient, kAmbient);
  f.get_checked("ambient_photons_per_s_per_pixel", s.ambient_photons_per_s_per_pixel, non_negative, "a number >= 0");
  f.get_checked("ambient_irradiance_w_m2", s.ambient_irradiance_w_m2, non_negative, "a number >= 0");
  f.get_checked("ambient_albedo", s.ambient_albedo, unit, "a value in [0, 1]");
  f.get_int("adc_bits", s.adc_bits, 1);
  if (s.adc_bits > 24) f.fail("adc_bits", "expected an integer in 1..24");
  f.get_checked("adc_gain_e_per_dn", s.adc_gain_e_per_dn, non_negative, "a number >= 0 (0 = full well / max code)");
  long long sc = s.saturation_code;
  if (f.get("saturation_code", sc) && (sc < -1 || sc >= (1ll << 31)))
    f.fail("saturation_code", "expected -1 or a code >= 0");
  s.saturation_code = sc;
  f.finish();
  return s;
}

nlohmann::json sensor_settings_to_json(const SensorSettings& s) {
  return {{"wavelength_m", s.wavelength_m},
          {"pixel_pitch_m", s.pixel_pitch_m},
          {"fill_factor", s.fill_factor},
          {"quantum_efficiency", s.quantum_efficiency},
          {"full_well_e", s.full_well_e},
          {"modulation_contrast", s.modulation_contrast},
          {"exposure_s", s.exposure_s},
          {"auto_exposure", s.auto_exposure},
          {"auto_exposure_fill", s.auto_exposure_fill},
          {"read_noise_e", s.read_noise_e},
          {"dark_current_e_per_s", s.dark_current_e_per_s},
          {"f_number", s.f_number},
          {"focal_length_m", s.focal_length_m},
          {"emitter_power_w", s.emitter_power_w},
          {"beam_solid_angle_sr", s.beam_solid_angle_sr},
          {"ambient", name_of(kAmbient, s.ambient)},
          {"ambient_photons_per_s_per_pixel", s.ambient_photons_per_s_per_pixel},
          {"ambient_irradiance_w_m2", s.ambient_irradiance_w_m2},
          {"ambient_albedo", s.ambient_albedo},
          {"adc_bits", s.adc_bits},
          {"adc_gain_e_per_dn", s.adc_gain_e_per_dn},
          {"saturation_code", s.saturation_code}};
}

SensorRig sensor_rig_from_json(const nlohmann::json& j, const std::string& file, const std::string& ptr) {
  Fields f(j, file, ptr);
  SensorRig r;
  std::string notes;
  f.get("notes", notes);  // free text: where the numbers come from
  f.get_enum("mode", r.mode, kModes);
  if (auto c = f.object("code")) r.code = code_from(std::move(*c));
  if (auto c = f.object("reference")) {
    r.reference = code_from(std::move(*c));
    r.has_reference = true;
  }
  if (auto c = f.object("illumination_response")) r.illumination_response = response_from(std::move(*c));
  if (auto c = f.object("demodulation_response")) r.demodulation_response = response_from(std::move(*c));
  f.get_int("harmonics", r.harmonics, 1);
  f.get_int("samples", r.samples, 1);
  f.get_enum("route", r.route, kRoutes);
  if (auto c = f.object("impulse")) {
    ImpulseSettings& s = r.impulse;
    c->get_checked("pulse_sigma_s", s.pulse_sigma_s, non_negative, "a number >= 0 (0 = delta pulse)");
    c->get_checked("response_sigma_s", s.response_sigma_s, non_negative, "a number >= 0");
    c->get_checked("bin_width_s", s.bin_width_s, positive, "a positive bin width");
    c->get_checked(
        "start_s", s.start_s, [](double v) { return v >= 0 || v == -1; }, "a time >= 0 or -1 (auto)");
    c->get_int("bins", s.bins, 0);
    c->finish();
  }
  if (const auto* px = f.raw("pixel")) r.pixel = sensor_settings_from_json(*px, file, f.pointer("pixel"));
  f.get("noise", r.noise);
  f.finish();
  try {
    validate(r);
  } catch (const tof::json::JsonError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    f.fail("", e.what());
  }
  return r;
}

nlohmann::json sensor_rig_to_json(const SensorRig& r) {
  nlohmann::json j{{"mode", name_of(kModes, r.mode)},
                   {"code", code_to(r.code)},
                   {"illumination_response", {{"bandwidth_hz", r.illumination_response.bandwidth_hz}}},
                   {"demodulation_response", {{"bandwidth_hz", r.demodulation_response.bandwidth_hz}}},
                   {"harmonics", r.harmonics},
                   {"route", name_of(kRoutes, r.route)},
                   {"pixel", sensor_settings_to_json(r.pixel)},
                   {"noise", r.noise}};
  if (r.has_reference) j["reference"] = code_to(r.reference);
  if (r.samples > 0) j["samples"] = r.samples;
  if (r.mode == SensorMode::Impulse)
    j["impulse"] = {{"pulse_sigma_s", r.impulse.pulse_sigma_s},
                    {"response_sigma_s", r.impulse.response_sigma_s},
                    {"bin_width_s", r.impulse.bin_width_s},
                    {"start_s", r.impulse.start_s},
                    {"bins", r.impulse.bins}};
  return j;
}

nlohmann::json sensor_meta(const SensorRig& r, const std::vector<double>& rig_f,
                           const std::vector<std::vector<double>>& offsets, double hs, double hw, int hb) {
  validate(r);
  nlohmann::json m = sensor_rig_to_json(r);
  auto coeffs = [](const std::vector<std::complex<double>>& ph) {
    std::vector<double> re, im;
    for (const auto& v : ph) {
      re.push_back(v.real());
      im.push_back(v.imag());
    }
    return nlohmann::json{{"m_min", -static_cast<int>(ph.size() / 2)}, {"re", re}, {"im", im}};
  };
  m["sample_delays_s"] = sample_delays(r, rig_f, offsets, hs, hw, hb);
  m["phase_convention"] =
      "y(t) = sum_k w_k phi(t - tau_k) + ambient; phi(s) = sum_m phi_hat_m exp(+j 2 pi m s / T); "
      "H(f) = sum_k w_k exp(-j 2 pi f tau_k)";
  m["units"] = {{"frames_clean", "electrons"}, {"frames_electrons", "electrons"}, {"frames", "DN"}, {"delays", "s"}};
  m["electrons_per_radiance"] = electrons_per_radiance(r.pixel);
  m["adc_gain_e_per_dn"] = adc_gain(r.pixel);
  m["saturation_code_effective"] = saturation_code(r.pixel);
  m["ambient_electrons_open_gate"] = ambient_electrons(r.pixel);
  m["dark_electrons"] = dark_electrons(r.pixel);
  if (r.mode == SensorMode::LockIn) {
    m["sample_order"] = "(frequency, phase step, y, x)";
    nlohmann::json per = nlohmann::json::array();
    for (double f : rig_f) {
      nlohmann::json e = coeffs(phi_hat(correlation_spec(r, f), r.harmonics));
      e["frequency_hz"] = f;
      per.push_back(e);
    }
    m["phi_hat"] = per;
    m["phase_offsets_rad"] = offsets;
  } else if (r.mode == SensorMode::Coded) {
    const auto spec = correlation_spec(r);
    m["sample_order"] = "(code delay n, y, x), delay n T / N";
    m["period_s"] = period_s(spec);
    if (spec.illumination.kind == CodeKind::Chips) {
      std::vector<std::uint8_t> b;
      for (double v : spec.illumination.chips) b.push_back(static_cast<std::uint8_t>(v != 0));
      m["chips"] = chips_to_string(b);
    }
    m["phi_hat"] = coeffs(phi_hat(spec, r.harmonics));
  } else {
    m["sample_order"] = "(time bin, y, x), bin j covers [start_s + j bin_width_s, start_s + (j+1) bin_width_s)";
    m["total_sigma_s"] = total_sigma_s(r.impulse);
  }
  return m;
}

}  // namespace tof::sensor
