#include "core/synth/texture_bake.h"

namespace scat::synth {
namespace {
// Tiling fbm over a texture of `size` texels with a base cell of `cell` texels.
float TileFbm(int x, int y, int size, int cell, uint32_t seed, int octaves, float gain = 0.5f) {
  return Fbm(static_cast<float>(x) / cell, static_cast<float>(y) / cell, seed, octaves, gain, size / cell);
}
}  // namespace

Texture BakeAsphalt(uint32_t seed, Vec3 base) {
  const int n = 512;
  return Texture(n, n, 0.02f, [&](int x, int y) {
    float grain = TileFbm(x, y, n, 4, seed, 3);
    float mid = TileFbm(x, y, n, 32, seed + 7, 3);
    float patch = TileFbm(x, y, n, 128, seed + 11, 2);  // repairs and wear, metres across
    float s = Rand2(x, y, seed + 13);
    float v = (0.75f + 0.35f * grain + 0.2f * (mid - 0.5f)) * (0.8f + 0.4f * patch);
    if (s > 0.93f) v *= 1.45f;       // light aggregate
    else if (s < 0.06f) v *= 0.55f;  // voids
    return base * v;
  });
}

Texture BakePaving(uint32_t seed, Vec3 base) {
  const int n = 256;  // 6.4 m
  return Texture(n, n, 0.025f, [&](int x, int y) {
    const int row = y / 16;
    const int xs = x + (row % 2) * 16;
    const int col = (xs / 32) % (n / 32);
    const int jx = xs % 32, jy = y % 16;
    float tone = 0.85f + 0.3f * Rand2(col, row, seed);
    float grain = TileFbm(x, y, n, 4, seed + 3, 2);
    float v = tone * (0.85f + 0.3f * grain);
    if (jx == 0 || jy == 0) v *= 0.45f;
    Vec3 tint = V(1.0f + 0.06f * (Rand2(col, row, seed + 5) - 0.5f), 1.0f, 1.0f - 0.05f * Rand2(col, row, seed + 6));
    return base * tint * v;
  });
}

Texture BakeBrick(uint32_t seed) {
  const int n = 512;  // 4.096 m at 8 mm: 16 bricks x 64 courses
  return Texture(n, n, 0.008f, [&](int x, int y) {
    const int row = y / 8;
    const int xs = x + (row % 2) * 16;
    const int col = (xs / 32) % 16;
    const int jx = xs % 32, jy = y % 8;
    float grain = TileFbm(x, y, n, 2, seed + 1, 3);
    if (jx == 0 || jy == 0) return V(0.55f, 0.53f, 0.5f) * (0.85f + 0.3f * grain);  // mortar
    float tone = 0.7f + 0.45f * Rand2(col, row, seed);
    float burn = Rand2(col, row, seed + 9) < 0.12f ? 0.6f : 1.0f;
    float edge = (jx == 1 || jy == 1) ? 0.85f : 1.0f;  // shadowed edge under the joint
    float v = tone * burn * edge * (0.8f + 0.4f * grain);
    return V(v, v * 0.93f, v * 0.88f);
  });
}

Texture BakePlaster(uint32_t seed) {
  const int n = 256;
  return Texture(n, n, 0.02f, [&](int x, int y) {
    float fine = TileFbm(x, y, n, 2, seed, 3);
    float stain = TileFbm(x, y, n, 64, seed + 5, 3);
    float streak = TileFbm(x * 8, y, n * 8, 64, seed + 11, 2);  // vertical rain streaks
    float v = 0.82f + 0.16f * (fine - 0.5f) - 0.22f * SmoothStep(0.55f, 0.8f, stain) - 0.08f * streak;
    return V(v, v, v);
  });
}

Texture BakeFoliage(uint32_t seed) {
  const int n = 256;
  return Texture(n, n, 0.02f, [&](int x, int y) {
    float leaves = TileFbm(x, y, n, 4, seed, 3, 0.6f);
    float clumps = TileFbm(x, y, n, 32, seed + 3, 2);
    float hue = TileFbm(x, y, n, 16, seed + 8, 2);
    float v = SmoothStep(0.25f, 0.75f, leaves * 0.7f + clumps * 0.5f);
    v = 0.12f + 0.95f * v;
    return V(v * (0.75f + 0.5f * hue), v, v * 0.7f);
  });
}

}  // namespace scat::synth

namespace scat::synth {
Texture BakeClouds(uint32_t seed) {
  const int n = 256;
  return Texture(n, n, 0.02f, [&](int x, int y) {
    const float v = TileFbm(x, y, n, 32, seed, 5);
    return V(v, v, v);
  });
}
}  // namespace scat::synth

namespace scat::synth {
const TextureSet& SharedTextures() {
  static const TextureSet set = [] {
    TextureSet t;
    t.asphalt = BakeAsphalt(101, V(0.13f, 0.13f, 0.14f));
    t.paving = BakePaving(102, V(0.46f, 0.44f, 0.41f));
    t.brick = BakeBrick(103);
    t.plaster = BakePlaster(104);
    t.foliage = BakeFoliage(105);
    t.clouds = BakeClouds(106);
    return t;
  }();
  return set;
}
}  // namespace scat::synth
