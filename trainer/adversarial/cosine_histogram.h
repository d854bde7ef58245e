// The distribution of cos(g_clean, g_adv), the cosine between the θ-gradients of the clean
// and the adversarial losses, over every training step: the paper's Figure 3 (negative-skewed
// without CGS, positive with it). Fixed bins over [−1, 1]; the counts are a tensor so that a
// checkpoint carries them and a resumed run's histogram equals an uninterrupted one's.
//
// Thread-safety: one training thread.
#pragma once

#include <torch/types.h>

#include <nlohmann/json.hpp>
#include <string>

#include "core/util/status.h"

namespace scat::adversarial {

class CosineHistogram {
 public:
  // Default: 40 bins of width 0.05.
  explicit CosineHistogram(int bins = 40);

  void Add(double cosine);  // clamped into [−1, 1]
  int64_t total() const;
  double mean() const;                                     // of the values added (exact, not binned)
  double fraction_negative() const;                        // of the values added
  const torch::Tensor& counts() const { return counts_; }  // (bins) int64

  // The state: counts, sum, number of negatives, as one double tensor (bins + 2).
  torch::Tensor State() const;
  // FAILED_PRECONDITION when the tensor does not have bins + 2 elements.
  Status Load(const torch::Tensor& state);

  // {"bins": [lo...], "counts": [...], "total": n, "mean": m, "fraction_negative": f}
  nlohmann::json ToJson() const;
  // A bar chart (OpenCV), written atomically as PNG. INVALID_ARGUMENT when empty.
  Status WritePng(const std::string& path, const std::string& title) const;

 private:
  int bins_;
  torch::Tensor counts_;
  double sum_ = 0;
  int64_t negative_ = 0;
};

}  // namespace scat::adversarial
