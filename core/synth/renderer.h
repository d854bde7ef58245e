// TinyCity's ray caster: one ray per pixel through the pixel's integer coordinates
// (u, v) -> K⁻¹ [u v 1]ᵀ, the convention Monodepth2's back-projection uses, so the depth it
// writes is exactly the z of the surface that coloured the pixel (no rasterisation mismatch).
//
// Per frame, objects are binned into 16x16-pixel screen tiles twice: by their projected
// bounds (primary rays) and by the bounds of their shadow volumes (shadow rays), so a pixel
// tests only the few objects that can matter to it. The street's planes (road, kerbs,
// pavements, façades and the side walls above lower roofs) are intersected analytically.
//
// Rows of pixels are shared between `threads` workers; every pixel is a pure function of the
// scene and the camera, so the output does not depend on the thread count.
// Ownership: a Renderer borrows the Scene, which must outlive it. Render() is const and
// thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include "core/synth/scene.h"

namespace scat::synth {

struct RenderOptions {
  // Worker threads per frame; 0 = std::thread::hardware_concurrency(). Default: 0.
  int threads = 0;
};

struct RenderedFrame {
  cv::Mat bgr;    // CV_8UC3
  cv::Mat depth;  // CV_32FC1, camera z in metres; 0 for sky and beyond max_depth_m
  cv::Mat label;  // CV_8UC1, a Surface per pixel
};

class Renderer {
 public:
  explicit Renderer(const Scene* scene, RenderOptions options = {});

  // REQUIRES: 0 <= frame < scene.trajectory.size().
  RenderedFrame Render(int frame) const;
  // Any camera state (street frame), e.g. for tests of known geometry.
  RenderedFrame RenderAt(const CameraState& camera) const;
  // The same into *out, reusing its buffers when they already have the frame's size: a
  // loop over frames then writes to memory it has touched before instead of fresh pages.
  // REQUIRES: out's matrices do not share their data with other cv::Mat headers.
  void RenderInto(const CameraState& camera, RenderedFrame* out) const;

 private:
  const Scene* scene_;
  RenderOptions options_;
};

}  // namespace scat::synth
