// Dataset options for the tests that compare frames with their exact depth (TinyCity): the
// depth ground truth loaded, no colour jitter, a chosen flip probability.
#pragma once

#include "trainer/data/dataset.h"

namespace scat::testing {

inline train::DatasetOptions ExactDepthOptions(int width, int height, double flip_prob) {
  train::DatasetOptions o;
  o.width = width;
  o.height = height;
  o.load_depth_gt = true;
  o.augment_options.flip_prob = flip_prob;
  o.augment_options.color_jitter_prob = 0.0;
  return o;
}

}  // namespace scat::testing
