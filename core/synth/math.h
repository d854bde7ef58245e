// Small float vector maths, integer hashing and value noise for the TinyCity renderer.
//
// Everything is inline and branch-light because it runs per pixel. Noise is built from an
// integer hash of lattice coordinates, so it is identical on every run and thread.
// Thread-safe: pure functions.
#pragma once

#include <cmath>
#include <cstdint>

namespace scat::synth {

struct Vec3 {
  float x = 0, y = 0, z = 0;
};
inline Vec3 V(float x, float y, float z) { return {x, y, z}; }
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
inline Vec3 operator*(Vec3 a, Vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline float Dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 Cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline float Length(Vec3 a) { return std::sqrt(Dot(a, a)); }
inline Vec3 Normalize(Vec3 a) { return a * (1.0f / Length(a)); }
inline Vec3 Mix(Vec3 a, Vec3 b, float t) { return a + (b - a) * t; }
inline float Clamp01(float v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }
inline float SmoothStep(float e0, float e1, float x) {
  float t = Clamp01((x - e0) / (e1 - e0));
  return t * t * (3 - 2 * t);
}
// std::floor without SSE4.1's roundss (baseline x86-64 expands floorf to a long sequence):
// the same value for every input except that -0 becomes +0, which nothing here can tell
// apart. |v| >= 2^23 is integral already; NaN and infinities pass through.
inline float Floor(float v) {
  if (!(std::fabs(v) < 8388608.0f)) return v;
  const float t = static_cast<float>(static_cast<int32_t>(v));
  return t > v ? t - 1.0f : t;
}
inline float Fract(float v) { return v - Floor(v); }

// 32-bit integer hash (lowbias32).
inline uint32_t Hash(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}
inline uint32_t Hash2(int32_t x, int32_t y, uint32_t seed) {
  return Hash(static_cast<uint32_t>(x) * 0x8da6b343U ^ static_cast<uint32_t>(y) * 0xd8163841U ^ seed * 0xcb1ab31fU);
}
// Uniform in [0, 1).
inline float HashUnit(uint32_t h) { return static_cast<float>(h >> 8) * (1.0f / 16777216.0f); }
inline float Rand2(int32_t x, int32_t y, uint32_t seed) { return HashUnit(Hash2(x, y, seed)); }

// Value noise in [0, 1], lattice period 1, smooth (C1) interpolation. `period` > 0 makes it
// tile with that many cells (for textures that wrap).
inline float ValueNoise(float x, float y, uint32_t seed, int period = 0) {
  float fx = Floor(x), fy = Floor(y);
  int32_t ix = static_cast<int32_t>(fx), iy = static_cast<int32_t>(fy);
  float tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  int32_t ix1 = ix + 1, iy1 = iy + 1;
  if (period > 0) {
    ix = ((ix % period) + period) % period;
    iy = ((iy % period) + period) % period;
    ix1 = (ix + 1) % period;
    iy1 = (iy + 1) % period;
  }
  float a = Rand2(ix, iy, seed), b = Rand2(ix1, iy, seed);
  float c = Rand2(ix, iy1, seed), d = Rand2(ix1, iy1, seed);
  return a + (b - a) * tx + (c - a + (a - b - c + d) * tx) * ty;
}

// Fractal sum of `octaves` value noises, each twice the frequency and `gain` the amplitude;
// normalised to [0, 1]. With `period` the base lattice tiles every `period` cells.
inline float Fbm(float x, float y, uint32_t seed, int octaves, float gain = 0.5f, int period = 0) {
  float sum = 0, amp = 1, norm = 0;
  for (int i = 0; i < octaves; ++i) {
    sum += amp * ValueNoise(x, y, seed + static_cast<uint32_t>(i) * 101u, period);
    norm += amp;
    amp *= gain;
    x *= 2;
    y *= 2;
    if (period > 0) period *= 2;
  }
  return sum / norm;
}

// Deterministic random numbers from a 64-bit state (SplitMix64): the generator's only source
// of randomness, so scenes do not depend on the standard library's distributions.
class Rng {
 public:
  explicit Rng(uint64_t seed) : s_(seed) {}
  uint64_t Next() {
    uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double Uniform() { return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  int Int(int lo, int hi_inclusive) { return lo + static_cast<int>(Next() % static_cast<uint64_t>(hi_inclusive - lo + 1)); }
  bool Chance(double p) { return Uniform() < p; }

 private:
  uint64_t s_;
};

}  // namespace scat::synth
