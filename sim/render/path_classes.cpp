#include "sim/render/path_classes.h"

#include <algorithm>
#include <cmath>

#include "tof/conventions.h"

namespace tof::render {

const char* channel_name(Channel c) {
  switch (c) {
    case Channel::Total: return "total";
    case Channel::Direct: return "direct";
    case Channel::Indirect: return "inter_reflection";
    case Channel::Specular: return "specular";
    case Channel::Bounce2: return "bounce_2";
    case Channel::Bounce3: return "bounce_3";
    case Channel::Bounce4Plus: return "bounce_4plus";
    case Channel::Subsurface: return "subsurface";
    case Channel::Fluorescence: return "fluorescence";
  }
  return "unknown";
}

std::vector<std::string> channel_names(const RenderSettings& s) {
  std::vector<std::string> names;
  if (!s.path_classes) {
    for (int c = 0; c < kNumChannels; ++c) names.push_back(channel_name(static_cast<Channel>(c)));
    return names;
  }
  for (Channel c : {Channel::Total, Channel::Direct, Channel::Indirect, Channel::Specular})
    names.push_back(channel_name(c));
  const std::vector<int>& b = s.bounce_classes;
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (i + 1 == b.size())
      names.push_back("bounce_" + std::to_string(b[i]) + "plus");
    else if (b[i + 1] == b[i] + 1)
      names.push_back("bounce_" + std::to_string(b[i]));
    else
      names.push_back("bounce_" + std::to_string(b[i]) + "to" + std::to_string(b[i + 1] - 1));
  }
  names.push_back(channel_name(Channel::Subsurface));
  names.push_back(channel_name(Channel::Fluorescence));
  return names;
}

int channel_index(const RenderSettings& s, Channel c) {
  const int ci = static_cast<int>(c);
  if (!s.path_classes) return ci < kNumChannels ? ci : -1;
  const int nb = static_cast<int>(s.bounce_classes.size());
  if (ci <= static_cast<int>(Channel::Specular)) return ci;
  if (c == Channel::Subsurface) return 4 + nb;
  if (c == Channel::Fluorescence) return 5 + nb;
  const int i = ci - static_cast<int>(Channel::Bounce2);
  return i < nb ? 4 + i : -1;
}

namespace {
constexpr int kD = 0, kI = 1, kS = 2;  // slots of direct, inter_reflection, specular
}  // namespace

void PixelAccum::init(int F, int T, const std::vector<double>* kf, const TransientAxis& ax,
                      const std::vector<int>& bounce_classes) {
  nf = F;
  nt = T;
  k = kf;
  axis = ax;
  bounce = bounce_classes;
  nb = static_cast<int>(bounce.size());
  nslots = 5 + nb;
  const int kSlots = nslots;
  acc.assign(kSlots, 0.0);
  ph.assign(static_cast<std::size_t>(kSlots) * F, 0.0);
  hist.assign(static_cast<std::size_t>(kSlots) * T, 0.0);
  touched_mark.assign(static_cast<std::size_t>(T), 0);
  touched.clear();
}

void PixelAccum::reset() {
  std::fill(acc.begin(), acc.end(), 0.0);
  std::fill(ph.begin(), ph.end(), std::complex<double>(0));
  for (std::uint32_t b : touched) {
    std::fill_n(hist.begin() + static_cast<std::ptrdiff_t>(b) * nslots, nslots, 0.0);
    touched_mark[b] = 0;
  }
  touched.clear();
}

void PixelAccum::add(Channel ch, int n, double w, double L, const FluorTrace* fl) {
  const int c = ch == Channel::Direct       ? kD
                : ch == Channel::Indirect   ? kI
                : ch == Channel::Specular   ? kS
                : ch == Channel::Subsurface ? 3 + nb
                                            : 4 + nb;
  // Bounce slot (inter-reflection only): the last class i with bounce[i] <= n.
  int cb = -1;
  if (ch == Channel::Indirect)
    for (int i = 0; i < nb; ++i)
      if (n >= bounce[i]) cb = 3 + i;
  acc[c] += w;
  if (cb >= 0) acc[cb] += w;
  for (int f = 0; f < nf; ++f) {
    // phase -2 pi f L / c: for L = 2d, phi = omega 2d / c (thesis sec. 2.2.1), sign per docs/conventions.md
    const double a = -(*k)[f] * L;
    std::complex<double> z(w * std::cos(a), w * std::sin(a));
    if (fl) {
      // Exponential delay of mean tau: H(f) = 1 / (1 + j 2 pi f tau) (thesis ch. 6).
      const double omega = (*k)[f] * kSpeedOfLight;
      for (int i = 0; i < fl->count; ++i) z /= std::complex<double>(1.0, omega * fl->tau[i]);
    }
    ph[c * nf + f] += z;
    if (cb >= 0) ph[cb * nf + f] += z;
  }
  if (nt > 0) {
    const double Lh = fl ? L + fl->delay_m : L;
    const double b = std::floor((Lh - axis.start_m) / axis.bin_width_m);
    if (b >= 0 && b < nt) {
      const std::size_t bi = static_cast<std::size_t>(b);
      if (!touched_mark[bi]) {
        touched_mark[bi] = 1;
        touched.push_back(static_cast<std::uint32_t>(bi));
      }
      double* row = hist.data() + bi * nslots;
      row[c] += w;
      if (cb >= 0) row[cb] += w;
    } else {
      ++out_of_range;
      out_of_range_w += w;
    }
  }
}

namespace {

// The output channels of one quantity from its per-slot values v(slot), passed to out(channel,
// value): total = (((direct + inter_reflection) + specular) + subsurface) + fluorescence; the
// path-class layout then every slot, the legacy layout direct + specular and the rest.
template <class V, class Out>
void combine_slots(const V& v, int nb, int nslots, bool classes, const Out& out) {
  const int kSS = 3 + nb, kFl = 4 + nb;
  out(0, v(kD) + v(kI) + v(kS) + v(kSS) + v(kFl));
  if (classes) {
    for (int c = 0; c < nslots; ++c) out(c + 1, v(c));
  } else {
    out(1, v(kD) + v(kS));
    out(2, v(kI) + v(kSS) + v(kFl));
  }
}

}  // namespace

void PixelAccum::store(RenderResult& res, std::size_t pix, std::size_t npix, double inv_spp, bool classes,
                       TileTransient* tt) {
  const int F = nf;
  if (!res.steady.empty())
    combine_slots([&](int slot) { return acc[slot] * inv_spp; }, nb, nslots, classes,
                  [&](int c, double x) { res.steady[c * npix + pix] = static_cast<float>(x); });
  for (int f = 0; f < F; ++f)
    combine_slots(
        [&](int slot) { return ph[slot * F + f] * inv_spp; }, nb, nslots, classes,
        [&](int c, std::complex<double> z) { res.phasors[(c * F + f) * npix + pix] = std::complex<float>(z); });
  if (!tt || nt == 0) return;
  std::sort(touched.begin(), touched.end());
  const int C = classes ? nslots + 1 : kNumChannels;
  std::uint32_t count = 0;
  float vals[64];
  for (std::uint32_t b : touched) {
    const double* row = hist.data() + static_cast<std::size_t>(b) * nslots;
    bool any = false;
    combine_slots([&](int slot) { return row[slot] * inv_spp; }, nb, nslots, classes,
                  [&](int c, double x) {
                    vals[c] = static_cast<float>(x);
                    any = any || vals[c] != 0.0f;
                  });
    if (!any) continue;
    tt->bin.push_back(b);
    tt->values.insert(tt->values.end(), vals, vals + C);
    ++count;
  }
  tt->count.push_back(count);
}

}  // namespace tof::render
