#include "core/synth/texture.h"

#include <algorithm>
#include <cstring>

namespace scat::synth {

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
}

Vec3 Texture::Bilinear(const Level& l, float x, float y) const {
  x -= 0.5f;
  y -= 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float tx = x - fx, ty = y - fy;
  const int mx = l.w - 1, my = l.h - 1;
  const int x0 = static_cast<int>(fx) & mx, y0 = static_cast<int>(fy) & my;
  const int x1 = (x0 + 1) & mx, y1 = (y0 + 1) & my;
  const uint16_t* a = &l.rgba[4 * (static_cast<size_t>(y0) * l.w + x0)];
  const uint16_t* b = &l.rgba[4 * (static_cast<size_t>(y0) * l.w + x1)];
  const uint16_t* c = &l.rgba[4 * (static_cast<size_t>(y1) * l.w + x0)];
  const uint16_t* d = &l.rgba[4 * (static_cast<size_t>(y1) * l.w + x1)];
  const float wa = (1 - tx) * (1 - ty), wb = tx * (1 - ty), wc = (1 - tx) * ty, wd = tx * ty;
  constexpr float k = 1.0f / 65535.0f;
  return {(wa * a[0] + wb * b[0] + wc * c[0] + wd * d[0]) * k, (wa * a[1] + wb * b[1] + wc * c[1] + wd * d[1]) * k,
          (wa * a[2] + wb * b[2] + wc * c[2] + wd * d[2]) * k};
}

Vec3 Texture::Sample(float u, float v, float footprint_m) const {
  // Wrap into a modest range first so that float texel coordinates keep their precision.
  const Level& l0 = levels_[0];
  float x = u * inv_texel_, y = v * inv_texel_;
  x -= std::floor(x / l0.w) * l0.w;
  y -= std::floor(y / l0.h) * l0.h;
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
  const float s0 = 1.0f / static_cast<float>(1 << i);
  if (t <= 0.0f || i + 1 >= static_cast<int>(levels_.size())) return Bilinear(levels_[i], x * s0, y * s0);
  Vec3 b = Bilinear(levels_[i + 1], x * s0 * 0.5f, y * s0 * 0.5f);
  if (t >= 1.0f) return b;
  return Mix(Bilinear(levels_[i], x * s0, y * s0), b, t);
}

}  // namespace scat::synth
