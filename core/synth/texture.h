// A tiling, mip-mapped RGB texture addressed in metres, for the TinyCity renderer.
//
// Texels are 16-bit linear albedo (no banding in dark asphalt after the gamma curve). Sizes
// are powers of two so that wrapping is a mask. Sample() picks the mip level from the
// world-space footprint of the pixel (isotropic trilinear filtering): far and grazing
// surfaces blur instead of shimmering, which keeps consecutive frames photometrically
// consistent, the signal self-supervised depth learns from.
//
// Immutable after construction; Sample() is thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "core/synth/math.h"

namespace scat::synth {

class Texture {
 public:
  Texture() = default;
  // texel(x, y) gives the linear albedo in [0, 1] of level-0 texel (x, y); the texture
  // covers width·texel_m by height·texel_m metres and repeats. REQUIRES: width and height
  // are powers of two ≥ 2.
  Texture(int width, int height, float texel_m, const std::function<Vec3(int x, int y)>& texel);

  bool empty() const { return levels_.empty(); }

  // Albedo at (u, v) metres with a pixel footprint of `footprint_m` metres.
  Vec3 Sample(float u, float v, float footprint_m) const;

 private:
  struct Level {
    int w = 0, h = 0;
    std::vector<uint16_t> rgba;  // 4 × w × h
  };
  Vec3 Bilinear(const Level& l, float x, float y) const;

  std::vector<Level> levels_;
  float inv_texel_ = 1;  // level-0 texels per metre
  // 1 / level-0 size (exact: sizes are powers of two), and 2^-i per level.
  float inv_w0_ = 1, inv_h0_ = 1;
  std::vector<float> level_scale_;
};

}  // namespace scat::synth
