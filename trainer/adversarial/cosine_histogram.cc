#include "trainer/adversarial/cosine_histogram.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/io/image.h"

namespace scat::adversarial {

CosineHistogram::CosineHistogram(int bins) : bins_(std::max(bins, 1)), counts_(torch::zeros({bins_}, torch::kLong)) {}

void CosineHistogram::Add(double cosine) {
  const double c = std::clamp(cosine, -1.0, 1.0);
  const int bin = std::min(bins_ - 1, static_cast<int>(std::floor((c + 1.0) / 2.0 * bins_)));
  counts_[bin] += 1;
  sum_ += c;
  if (c < 0) ++negative_;
}

int64_t CosineHistogram::total() const { return counts_.sum().item<int64_t>(); }
double CosineHistogram::mean() const { return total() > 0 ? sum_ / static_cast<double>(total()) : 0; }
double CosineHistogram::fraction_negative() const {
  return total() > 0 ? static_cast<double>(negative_) / static_cast<double>(total()) : 0;
}

torch::Tensor CosineHistogram::State() const {
  return torch::cat({counts_.to(torch::kDouble), torch::tensor({sum_, static_cast<double>(negative_)}, torch::kDouble)});
}

Status CosineHistogram::Load(const torch::Tensor& state) {
  if (state.dim() != 1 || state.size(0) != bins_ + 2) {
    return FailedPreconditionError("cosine histogram state has " + std::to_string(state.numel()) + " values, expected " +
                                   std::to_string(bins_ + 2));
  }
  auto s = state.to(torch::kDouble).cpu();
  counts_ = s.slice(0, 0, bins_).round().to(torch::kLong);
  sum_ = s[bins_].item<double>();
  negative_ = static_cast<int64_t>(std::llround(s[bins_ + 1].item<double>()));
  return Status::Ok();
}

nlohmann::json CosineHistogram::ToJson() const {
  nlohmann::json lo = nlohmann::json::array(), counts = nlohmann::json::array();
  for (int b = 0; b < bins_; ++b) {
    lo.push_back(-1.0 + 2.0 * b / bins_);
    counts.push_back(counts_[b].item<int64_t>());
  }
  return {{"bin_lower_edges", lo}, {"bin_width", 2.0 / bins_}, {"counts", counts},
          {"total", total()},      {"mean", mean()},           {"fraction_negative", fraction_negative()}};
}

Status CosineHistogram::WritePng(const std::string& path, const std::string& title) const {
  if (total() == 0) return InvalidArgumentError("no cosine values to plot");
  const int W = 800, H = 420, left = 60, right = 20, top = 50, bottom = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar axis(60, 60, 60);
  const int64_t peak = counts_.max().item<int64_t>();
  const double bar_w = static_cast<double>(W - left - right) / bins_;
  for (int b = 0; b < bins_; ++b) {
    const int64_t n = counts_[b].item<int64_t>();
    const int x0 = left + static_cast<int>(b * bar_w), x1 = left + static_cast<int>((b + 1) * bar_w) - 1;
    const int y = H - bottom - static_cast<int>(static_cast<double>(n) / static_cast<double>(peak) * (H - top - bottom));
    const bool negative = b < bins_ / 2;
    cv::rectangle(img, cv::Point(x0, y), cv::Point(x1, H - bottom), negative ? cv::Scalar(60, 60, 200) : cv::Scalar(180, 110, 40),
                  cv::FILLED);
  }
  cv::rectangle(img, cv::Point(left, top), cv::Point(W - right, H - bottom), axis, 1);
  const int zero_x = left + (W - left - right) / 2;
  cv::line(img, cv::Point(zero_x, top), cv::Point(zero_x, H - bottom), axis, 1);
  for (int i = 0; i <= 4; ++i) {
    const double v = -1.0 + 0.5 * i;
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.1f", v);
    cv::putText(img, buf, cv::Point(left + i * (W - left - right) / 4 - 10, H - bottom + 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, axis,
                1, cv::LINE_AA);
  }
  char peak_text[32];
  std::snprintf(peak_text, sizeof peak_text, "%lld", static_cast<long long>(peak));
  cv::putText(img, peak_text, cv::Point(8, top + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, axis, 1, cv::LINE_AA);
  cv::putText(img, "cos(g_clean, g_adv)", cv::Point(W / 2 - 70, H - 12), cv::FONT_HERSHEY_SIMPLEX, 0.5, axis, 1, cv::LINE_AA);
  char stats[128];
  std::snprintf(stats, sizeof stats, "%s   n=%lld  mean=%.3f  negative=%.1f%%", title.c_str(), static_cast<long long>(total()),
                mean(), 100.0 * fraction_negative());
  cv::putText(img, stats, cv::Point(left, 30), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return ::scat::WritePng(path, img);
}

}  // namespace scat::adversarial
