// Flip averaging: the blend's edge ramps and middle mean by hand, and through the estimator the
// model sees each image with its mirror in one batch.
#include "core/estimator/flip_averaged_model.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>

#include "core/estimator/depth_estimator.h"

namespace scat {
namespace {

TEST(FlipAverageTest, BlendTrustsTheMirrorAtTheLeftEdgeAndAveragesTheMiddle) {
  const int64_t w = 101;  // u = column / 100
  const auto l = torch::full({1, 1, 2, w}, 0.2f), r = torch::full({1, 1, 2, w}, 0.6f);
  const auto out = BlendFlippedDisparities(l, r);
  EXPECT_NEAR(out[0][0][0][0].item<float>(), 0.6f, 1e-6);      // u = 0: the mirror's (r)
  EXPECT_NEAR(out[0][0][0][w - 1].item<float>(), 0.2f, 1e-6);  // u = 1: the image's own (l)
  EXPECT_NEAR(out[0][0][1][50].item<float>(), 0.4f, 1e-6);     // the middle: the mean
  // u = 0.07: left ramp 1 - 20·0.02 = 0.6 → 0.6·r + 0.4·mean.
  EXPECT_NEAR(out[0][0][0][7].item<float>(), 0.6f * 0.6f + 0.4f * 0.4f, 1e-6);
  // Equal inputs come back unchanged everywhere.
  EXPECT_LT((BlendFlippedDisparities(l, l) - l).abs().max().item<float>(), 1e-6);
}

// Disparity = the red channel, and the batch size each call saw.
class RedModel : public DepthModel {
 public:
  RedModel() {
    meta_.architecture.width = 128;
    meta_.architecture.height = 64;
    meta_.depth_scale = 1.0;
  }
  StatusOr<torch::Tensor> Predict(const torch::Tensor& images) const override {
    last_batch_ = images.size(0);
    return images.select(1, 0).unsqueeze(1).clamp(0.01, 0.99);
  }
  const CheckpointMetadata& metadata() const override { return meta_; }
  torch::Device device() const override { return torch::kCPU; }
  mutable int64_t last_batch_ = 0;

 private:
  CheckpointMetadata meta_;
};

TEST(FlipAverageTest, EstimatorRunsTheImageAndItsMirrorInOneBatch) {
  auto model = std::make_shared<RedModel>();
  DepthEstimatorOptions o;
  o.flip_average = true;
  auto est = DepthEstimator::Create(model, o);
  ASSERT_TRUE(est.ok()) << est.status();
  // Red rises left to right, so the mirror's red falls: flipped back it is the same ramp, and
  // every blend of the two reproduces the ramp (without the flip back it would not).
  cv::Mat img(64, 128, CV_8UC3);
  for (int c = 0; c < 128; ++c) img.col(c).setTo(cv::Scalar(0, 0, 2 * c));
  auto r = (*est)->Estimate(img);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(model->last_batch_, 2);
  for (int c : {0, 5, 64, 120}) {
    EXPECT_NEAR(r->disparity.at<float>(10, c), std::clamp(2.f * c / 255.f, 0.01f, 0.99f), 1e-5) << c;
  }
  std::vector<cv::Mat> two = {img, img};
  auto b = (*est)->EstimateBatch(two);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(model->last_batch_, 4);
}

}  // namespace
}  // namespace scat
