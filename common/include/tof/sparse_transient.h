// A time histogram stored sparse: per pixel, only the bins that hold light. The renderer
// produces it (its memory grows with the light, not with pixels x bins x channels), the sensor
// correlates codes with it, the tools write it to disk (docs/formats.md, "Transient") and expand
// it to the dense (C, H, W, T) array on request.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace tof {

// Compressed sparse rows over pixels (row-major pixel index p = row * W + col): the entries of
// pixel p are i in [offsets[p], offsets[p + 1]), at bin[i] (strictly ascending inside a pixel),
// with the value of channel c at values[i * channels + c]. A bin without an entry is 0 in every
// channel. Empty (no offsets) when the render kept no histogram.
struct SparseTransient {
  int channels = 0;                    // C
  std::size_t pixels = 0;              // H * W
  int bins = 0;                        // T, the length of the histogram axis
  std::vector<std::uint64_t> offsets;  // (pixels + 1)
  std::vector<std::uint32_t> bin;      // (nnz)
  std::vector<float> values;           // (nnz, C)

  bool empty() const { return offsets.empty(); }
  std::size_t nnz() const { return bin.size(); }
  std::uint64_t begin(std::size_t p) const { return offsets[p]; }
  std::uint64_t end(std::size_t p) const { return offsets[p + 1]; }

  // Adds channel c of pixel p into out[0 .. bins) (the caller zeroes it).
  void add_row(int c, std::size_t p, float* out) const {
    for (std::uint64_t i = offsets[p]; i < offsets[p + 1]; ++i) out[bin[i]] += values[i * channels + c];
  }
  // The dense array (C, pixels, bins), C order. Memory C x pixels x bins floats: for tests and
  // small renders; writers stream rows instead.
  std::vector<float> dense() const {
    std::vector<float> out(static_cast<std::size_t>(channels) * pixels * bins, 0.0f);
    if (empty()) return out;
    for (int c = 0; c < channels; ++c)
      for (std::size_t p = 0; p < pixels; ++p) add_row(c, p, out.data() + (c * pixels + p) * bins);
    return out;
  }
  // From a dense (C, pixels, bins) array: the entries where any channel is non-zero.
  static SparseTransient from_dense(int channels, std::size_t pixels, int bins, const float* data) {
    SparseTransient s;
    s.channels = channels;
    s.pixels = pixels;
    s.bins = bins;
    s.offsets.assign(pixels + 1, 0);
    for (std::size_t p = 0; p < pixels; ++p) {
      for (int t = 0; t < bins; ++t) {
        bool any = false;
        for (int c = 0; c < channels; ++c) any = any || data[(c * pixels + p) * bins + t] != 0.0f;
        if (!any) continue;
        s.bin.push_back(static_cast<std::uint32_t>(t));
        for (int c = 0; c < channels; ++c) s.values.push_back(data[(c * pixels + p) * bins + t]);
      }
      s.offsets[p + 1] = s.bin.size();
    }
    return s;
  }
  // wa a + wb b entry by entry (same channels, pixels and bins): the rows merged, a bin kept
  // when either holds it. Sums in double, rounded to float once.
  static SparseTransient weighted_sum(const SparseTransient& a, double wa, const SparseTransient& b, double wb) {
    if (a.channels != b.channels || a.pixels != b.pixels || a.bins != b.bins)
      throw std::invalid_argument("SparseTransient::weighted_sum: layouts differ");
    SparseTransient s;
    s.channels = a.channels;
    s.pixels = a.pixels;
    s.bins = a.bins;
    if (a.empty() && b.empty()) return s;
    const std::size_t C = static_cast<std::size_t>(a.channels);
    // The union's size first, so that the arrays are allocated once, exactly.
    std::size_t n = 0;
    for (std::size_t p = 0; p < a.pixels; ++p)
      for_union(a, b, p, [&](std::uint64_t, std::uint64_t, bool, bool) { ++n; });
    s.offsets.assign(a.pixels + 1, 0);
    s.bin.reserve(n);
    s.values.reserve(n * C);
    for (std::size_t p = 0; p < a.pixels; ++p) {
      for_union(a, b, p, [&](std::uint64_t i, std::uint64_t j, bool take_a, bool take_b) {
        s.bin.push_back(take_a ? a.bin[i] : b.bin[j]);
        for (std::size_t c = 0; c < C; ++c) {
          const double va = take_a ? static_cast<double>(a.values[i * C + c]) : 0.0;
          const double vb = take_b ? static_cast<double>(b.values[j * C + c]) : 0.0;
          s.values.push_back(static_cast<float>(wa * va + wb * vb));
        }
      });
      s.offsets[p + 1] = s.bin.size();
    }
    return s;
  }
  // Walks the union of pixel p's rows in a and b in ascending bin order: f(i, j, take_a, take_b)
  // once per bin, take_a / take_b saying whether a's entry i / b's entry j holds that bin. Either
  // may be empty (no offsets).
  template <class F>
  static void for_union(const SparseTransient& a, const SparseTransient& b, std::size_t p, F&& f) {
    std::uint64_t i = a.empty() ? 0 : a.begin(p), ie = a.empty() ? 0 : a.end(p);
    std::uint64_t j = b.empty() ? 0 : b.begin(p), je = b.empty() ? 0 : b.end(p);
    while (i < ie || j < je) {
      const bool take_a = i < ie && (j >= je || a.bin[i] <= b.bin[j]);
      const bool take_b = j < je && (i >= ie || b.bin[j] <= a.bin[i]);
      f(i, j, take_a, take_b);
      i += take_a;
      j += take_b;
    }
  }
  bool operator==(const SparseTransient& o) const {
    return channels == o.channels && pixels == o.pixels && bins == o.bins && offsets == o.offsets && bin == o.bin &&
           values == o.values;
  }
  bool operator!=(const SparseTransient& o) const { return !(*this == o); }
  // Throws std::invalid_argument naming `what` when the arrays are not a valid layout (sizes,
  // offsets monotone and ending at nnz, bins ascending inside a pixel and < bins).
  void check(const std::string& what) const {
    auto bad = [&](const std::string& m) { throw std::invalid_argument(what + ": " + m); };
    if (empty()) return;
    if (channels < 1 || bins < 1) bad("needs at least one channel and one bin");
    if (offsets.size() != pixels + 1) bad("offsets must hold pixels + 1 entries");
    if (offsets[0] != 0 || offsets[pixels] != bin.size()) bad("offsets must start at 0 and end at the entry count");
    if (values.size() != bin.size() * static_cast<std::size_t>(channels)) bad("values must be (entries, channels)");
    for (std::size_t p = 0; p < pixels; ++p) {
      if (offsets[p + 1] < offsets[p]) bad("offsets must not decrease (pixel " + std::to_string(p) + ")");
      for (std::uint64_t i = offsets[p]; i < offsets[p + 1]; ++i)
        if (bin[i] >= static_cast<std::uint32_t>(bins) || (i > offsets[p] && bin[i] <= bin[i - 1]))
          bad("bins must ascend inside a pixel and lie below " + std::to_string(bins) + " (pixel " + std::to_string(p) +
              ")");
    }
  }
};

}  // namespace tof
