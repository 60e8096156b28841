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
}

void PixelAccum::reset() {
  std::fill(acc.begin(), acc.end(), 0.0);
  std::fill(ph.begin(), ph.end(), std::complex<double>(0));
  std::fill(hist.begin(), hist.end(), 0.0);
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
      hist[c * nt + static_cast<int>(b)] += w;
      if (cb >= 0) hist[cb * nt + static_cast<int>(b)] += w;
    } else {
      ++out_of_range;
      out_of_range_w += w;
    }
  }
}

void PixelAccum::store(RenderResult& res, std::size_t pix, std::size_t npix, double inv_spp, bool classes) const {
  const int F = nf, T = nt, kSlots = nslots, kSS = 3 + nb, kFl = 4 + nb;
  if (!res.steady.empty()) {
    const double d = acc[kD] * inv_spp, i = acc[kI] * inv_spp, sp = acc[kS] * inv_spp, ss = acc[kSS] * inv_spp,
                 fl = acc[kFl] * inv_spp;
    res.steady[0 * npix + pix] = static_cast<float>(d + i + sp + ss + fl);
    if (classes) {
      for (int c = 0; c < kSlots; ++c) res.steady[(c + 1) * npix + pix] = static_cast<float>(acc[c] * inv_spp);
    } else {
      res.steady[1 * npix + pix] = static_cast<float>(d + sp);
      res.steady[2 * npix + pix] = static_cast<float>(i + ss + fl);
    }
  }
  for (int f = 0; f < F; ++f) {
    auto v = [&](int slot) { return ph[slot * F + f] * inv_spp; };
    res.phasors[(0 * F + f) * npix + pix] = std::complex<float>(v(kD) + v(kI) + v(kS) + v(kSS) + v(kFl));
    if (classes) {
      for (int c = 0; c < kSlots; ++c) res.phasors[((c + 1) * F + f) * npix + pix] = std::complex<float>(v(c));
    } else {
      res.phasors[(1 * F + f) * npix + pix] = std::complex<float>(v(kD) + v(kS));
      res.phasors[(2 * F + f) * npix + pix] = std::complex<float>(v(kI) + v(kSS) + v(kFl));
    }
  }
  for (int b = 0; b < T; ++b) {
    auto v = [&](int slot) { return hist[static_cast<std::size_t>(slot) * T + b] * inv_spp; };
    res.transient[(0 * npix + pix) * T + b] = static_cast<float>(v(kD) + v(kI) + v(kS) + v(kSS) + v(kFl));
    if (classes) {
      for (int c = 0; c < kSlots; ++c) res.transient[((c + 1) * npix + pix) * T + b] = static_cast<float>(v(c));
    } else {
      res.transient[(1 * npix + pix) * T + b] = static_cast<float>(v(kD) + v(kS));
      res.transient[(2 * npix + pix) * T + b] = static_cast<float>(v(kI) + v(kSS) + v(kFl));
    }
  }
}

}  // namespace tof::render
