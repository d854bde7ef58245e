// Test fixtures for the evaluator: a tiny KITTI-layout dataset with hand-set annotated
// ground truth, and fake DepthModels.
#pragma once

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

#include "core/estimator/depth_model.h"
#include "core/io/depth_png.h"
#include "core/io/image.h"
#include "core/kitti/layout.h"
#include "core/kitti/split.h"

namespace scat::eval::testing {

inline constexpr char kFolder[] = "2000_01_01/2000_01_01_drive_0001_sync";

// Two 64x32 frames. The Eigen crop of 64x32 keeps rows 13..30 and columns 2..60.
//   frame 0: gt 2, 4, 8 m inside the crop (median 4), plus 50 m outside the crop (row 0) and
//            100 m inside it (beyond 80 m): both ignored.
//   frame 1: gt 10, 10, 10, 20 m (median 10).
// Images are a horizontal gradient (different in every column) so corruptions change them.
inline std::vector<kitti::SplitEntry> WriteTinyDataset(const std::string& root) {
  std::vector<kitti::SplitEntry> entries = {{kFolder, 0, 'l'}, {kFolder, 1, 'l'}};
  const std::vector<std::vector<std::pair<cv::Point, float>>> gts = {
      {{{10, 20}, 2.f}, {{11, 20}, 4.f}, {{12, 20}, 8.f}, {{10, 0}, 50.f}, {{30, 25}, 100.f}},
      {{{5, 15}, 10.f}, {{6, 15}, 10.f}, {{7, 15}, 10.f}, {{50, 29}, 20.f}}};
  for (size_t i = 0; i < entries.size(); ++i) {
    cv::Mat img(32, 64, CV_8UC3);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 64; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 4, 128, 255 - x * 3 - int(i) * 20);
    EXPECT_TRUE(WritePng(kitti::ImagePath(root, kFolder, entries[i].frame), img).ok());
    cv::Mat gt(32, 64, CV_32F, cv::Scalar(0));
    for (const auto& [p, d] : gts[i]) gt.at<float>(p) = d;
    EXPECT_TRUE(WriteDepthPng(kitti::DepthGtPath(root, kFolder, entries[i].frame), gt).ok());
  }
  return entries;
}

// A DepthModel whose disparity is fn(images); input 64x64, depth range [min_depth, max_depth].
class FakeModel : public DepthModel {
 public:
  using Fn = std::function<torch::Tensor(const torch::Tensor&)>;
  FakeModel(Fn fn, double min_depth = 0.1, double max_depth = 100) : fn_(std::move(fn)) {
    meta_.architecture.width = 64;
    meta_.architecture.height = 64;
    meta_.architecture.min_depth = min_depth;
    meta_.architecture.max_depth = max_depth;
  }
  StatusOr<torch::Tensor> Predict(const torch::Tensor& images) const override { return fn_(images); }
  const CheckpointMetadata& metadata() const override { return meta_; }
  torch::Device device() const override { return torch::kCPU; }

 private:
  Fn fn_;
  CheckpointMetadata meta_;
};

// Sigmoid disparity 0 everywhere: depth = max_depth.
inline torch::Tensor ZeroDisparity(const torch::Tensor& images) {
  return torch::zeros({images.size(0), 1, images.size(2), images.size(3)});
}

// Disparity from the image: 0.1 + 0.8 * red channel (so corruptions change the prediction).
inline torch::Tensor RedDisparity(const torch::Tensor& images) {
  return images.select(1, 0).unsqueeze(1) * 0.8 + 0.1;
}

}  // namespace scat::eval::testing
