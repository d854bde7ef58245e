#include "core/synth/texture.h"

#include <algorithm>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace scat::synth {
namespace {
// Four float lanes (GCC/Clang vector extensions: SSE on x86-64, NEON on ARM).
typedef float F4 __attribute__((vector_size(16)));

// One texel's four uint16 channels as floats.
inline F4 Texel(const uint16_t* p) {
#if defined(__SSE2__)
  const __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
  return reinterpret_cast<F4>(_mm_cvtepi32_ps(_mm_unpacklo_epi16(v, _mm_setzero_si128())));
#else
  return F4{static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]), static_cast<float>(p[3])};
#endif
}
}  // namespace

Texture::Texture(int width, int height, float texel_m, const std::function<Vec3(int x, int y)>& texel)
    : inv_texel_(1.0f / texel_m) {
  Level l0;
  l0.w = width;
  l0.h = height;
  l0.rgba.resize(4 * static_cast<size_t>(width) * height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      Vec3 c = texel(x, y);
      uint16_t* p = &l0.rgba[4 * (static_cast<size_t>(y) * width + x)];
      p[0] = static_cast<uint16_t>(Clamp01(c.x) * 65535.0f + 0.5f);
      p[1] = static_cast<uint16_t>(Clamp01(c.y) * 65535.0f + 0.5f);
      p[2] = static_cast<uint16_t>(Clamp01(c.z) * 65535.0f + 0.5f);
      p[3] = 0;
    }
  levels_.push_back(std::move(l0));
  while (levels_.back().w > 1 && levels_.back().h > 1) {
    const Level& s = levels_.back();
    Level d;
    d.w = s.w / 2;
    d.h = s.h / 2;
    d.rgba.resize(4 * static_cast<size_t>(d.w) * d.h);
    for (int y = 0; y < d.h; ++y)
      for (int x = 0; x < d.w; ++x)
        for (int c = 0; c < 3; ++c) {
          auto at = [&](int xx, int yy) { return static_cast<uint32_t>(s.rgba[4 * (static_cast<size_t>(yy) * s.w + xx) + c]); };
          d.rgba[4 * (static_cast<size_t>(y) * d.w + x) + c] =
              static_cast<uint16_t>((at(2 * x, 2 * y) + at(2 * x + 1, 2 * y) + at(2 * x, 2 * y + 1) + at(2 * x + 1, 2 * y + 1) + 2) / 4);
        }
    levels_.push_back(std::move(d));
  }
  inv_w0_ = 1.0f / static_cast<float>(width);
  inv_h0_ = 1.0f / static_cast<float>(height);
  for (size_t i = 0; i < levels_.size(); ++i) level_scale_.push_back(1.0f / static_cast<float>(1 << i));
}

Vec3 Texture::Bilinear(const Level& l, float x, float y) const {
  x -= 0.5f;
  y -= 0.5f;
  const float fx = Floor(x), fy = Floor(y);
  const float tx = x - fx, ty = y - fy;
  const int mx = l.w - 1, my = l.h - 1;
  const int x0 = static_cast<int>(fx) & mx, y0 = static_cast<int>(fy) & my;
  const int x1 = (x0 + 1) & mx, y1 = (y0 + 1) & my;
  const uint16_t* row0 = l.rgba.data() + 4 * static_cast<size_t>(y0) * l.w;
  const uint16_t* row1 = l.rgba.data() + 4 * static_cast<size_t>(y1) * l.w;
  const float wa = (1 - tx) * (1 - ty), wb = tx * (1 - ty), wc = (1 - tx) * ty, wd = tx * ty;
  // The four texels' channels in parallel lanes; each lane does the scalar sum in the same
  // order, so the result is bit-identical to channel-by-channel arithmetic.
  const F4 s = (wa * Texel(row0 + 4 * x0) + wb * Texel(row0 + 4 * x1) + wc * Texel(row1 + 4 * x0) +
                wd * Texel(row1 + 4 * x1)) *
               (1.0f / 65535.0f);
  return {s[0], s[1], s[2]};
}

Vec3 Texture::Sample(float u, float v, float footprint_m) const {
  // Wrap into a modest range first so that float texel coordinates keep their precision.
  const Level& l0 = levels_[0];
  float x = u * inv_texel_, y = v * inv_texel_;
  x -= Floor(x * inv_w0_) * l0.w;
  y -= Floor(y * inv_h0_) * l0.h;
  const float texels = footprint_m * inv_texel_;
  if (texels <= 1.0f) return Bilinear(l0, x, y);
  // log2 from the float's exponent and a linear mantissa: exact at powers of two, monotonic,
  // and plenty for choosing and blending mip levels.
  uint32_t bits;
  std::memcpy(&bits, &texels, sizeof(bits));
  const float log2t = static_cast<float>(static_cast<int>(bits >> 23) - 127) + static_cast<float>(bits & 0x7fffffu) * (1.0f / 8388608.0f);
  const float lod = std::min(log2t, static_cast<float>(levels_.size() - 1));
  const int i = static_cast<int>(lod);
  // Blend two levels only in the middle of each octave (a narrowed trilinear filter): still
  // continuous in the footprint, at about half the cost.
  const float t = SmoothStep(0.25f, 0.75f, lod - i);
  const float s0 = level_scale_[i];
  if (t <= 0.0f || i + 1 >= static_cast<int>(levels_.size())) return Bilinear(levels_[i], x * s0, y * s0);
  Vec3 b = Bilinear(levels_[i + 1], x * s0 * 0.5f, y * s0 * 0.5f);
  if (t >= 1.0f) return b;
  return Mix(Bilinear(levels_[i], x * s0, y * s0), b, t);
}

}  // namespace scat::synth
