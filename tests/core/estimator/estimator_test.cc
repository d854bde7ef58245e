#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>

#include "core/checkpoint/model_checkpoint.h"
#include "core/io/file.h"
#include "core/estimator/depth_estimator.h"
#include "core/estimator/flip_averaged_model.h"
#include "core/model/disp_to_depth.h"
#include "tests/test_util.h"

namespace scat {
namespace {
using testing::MaxRelativeError;

// Disparity = mean of the red channel (so RGB/BGR handling shows), at the input's size.
class RedChannelModel : public DepthModel {
 public:
  RedChannelModel() {
    meta_.architecture.width = 128;
    meta_.architecture.height = 64;
    meta_.depth_scale = 2.0;
  }
  StatusOr<torch::Tensor> Predict(const torch::Tensor& images) const override {
    last_size_ = {images.size(2), images.size(3)};
    last_batch_ = images.size(0);
    return images.select(1, 0).unsqueeze(1).clamp(0.01, 0.99);
  }
  const CheckpointMetadata& metadata() const override { return meta_; }
  torch::Device device() const override { return torch::kCPU; }
  mutable std::pair<int64_t, int64_t> last_size_;
  mutable int64_t last_batch_ = 0;

 private:
  CheckpointMetadata meta_;
};

TEST(DepthEstimatorTest, AnyInputSizeComesBackAtItsOwnSize) {
  auto model = std::make_shared<RedChannelModel>();
  auto est = DepthEstimator::Create(model);
  ASSERT_TRUE(est.ok());
  for (auto [w, h] : {std::pair{1242, 375}, std::pair{100, 37}, std::pair{128, 64}, std::pair{31, 300}}) {
    cv::Mat img(h, w, CV_8UC3, cv::Scalar(0, 0, 128));  // BGR: red = 128
    auto r = (*est)->Estimate(img, PixelOrder::kBgr);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->depth.cols, w);
    EXPECT_EQ(r->depth.rows, h);
    EXPECT_EQ(r->disparity.size(), r->depth.size());
    EXPECT_EQ(model->last_size_, (std::pair<int64_t, int64_t>{64, 128}));
    const float d = 128.f / 255.f;
    EXPECT_NEAR(r->disparity.at<float>(h / 2, w / 2), d, 1e-5);
    // depth = depth_scale / (0.01 + 9.99·disp)
    EXPECT_NEAR(r->depth.at<float>(h / 2, w / 2), 2.0 / (0.01 + 9.99 * d), 1e-4);
  }
}

TEST(DepthEstimatorTest, PixelOrderIsHonoured) {
  auto est = *DepthEstimator::Create(std::make_shared<RedChannelModel>());
  cv::Mat img(64, 128, CV_8UC3, cv::Scalar(200, 0, 50));  // first channel 200, third 50
  auto bgr = est->Estimate(img, PixelOrder::kBgr);
  auto rgb = est->Estimate(img, PixelOrder::kRgb);
  EXPECT_NEAR(bgr->disparity.at<float>(10, 10), 50 / 255.f, 1e-5);
  EXPECT_NEAR(rgb->disparity.at<float>(10, 10), 200 / 255.f, 1e-5);
}

TEST(DepthEstimatorTest, BadImagesAreInvalidArgument) {
  auto est = *DepthEstimator::Create(std::make_shared<RedChannelModel>());
  EXPECT_EQ(est->Estimate(cv::Mat()).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(est->Estimate(cv::Mat(10, 10, CV_8UC1)).status().code(), StatusCode::kInvalidArgument);
  auto s16 = est->Estimate(cv::Mat(10, 10, CV_16UC3));
  EXPECT_EQ(s16.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s16.status().message().find("8-bit with 3 channels"), std::string::npos);
  // One bad image fails the batch with its index.
  auto batch = est->EstimateBatch({cv::Mat(10, 10, CV_8UC3), cv::Mat()});
  EXPECT_NE(batch.status().message().find("image 1"), std::string::npos) << batch.status();
}

TEST(DepthEstimatorTest, InputSizeOverrideIsRoundedToNetworkSides) {
  EXPECT_EQ(RoundToNetworkSide(100), 96);
  EXPECT_EQ(RoundToNetworkSide(112), 128);
  EXPECT_EQ(RoundToNetworkSide(10), 64);
  DepthEstimatorOptions o;
  o.input_width = 1242;
  o.input_height = 375;
  auto model = std::make_shared<RedChannelModel>();
  auto est = *DepthEstimator::Create(model, o);
  EXPECT_EQ(est->input_width(), 1248);
  EXPECT_EQ(est->input_height(), 384);
  ASSERT_TRUE(est->Estimate(cv::Mat(375, 1242, CV_8UC3, cv::Scalar::all(9))).ok());
  EXPECT_EQ(model->last_size_, (std::pair<int64_t, int64_t>{384, 1248}));
}

class RealModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    torch::manual_seed(5);
    Architecture a;
    a.width = 128;
    a.height = 64;
    a.kappa = 0.7;
    net_ = DepthNet(a);
    net_->eval();
    ASSERT_TRUE(SaveModel(dir_ / "m.ckpt", CheckpointMetadata{}, net_, nullptr).ok());
  }
  testing::TempDir dir_;
  DepthNet net_{nullptr};
};

TEST_F(RealModelTest, FastAndPlainPathsAgreeWithTheModule) {
  DepthEstimatorOptions fast, plain;
  plain.fast_path = false;
  auto a = DepthEstimator::Create(dir_ / "m.ckpt", fast);
  auto b = DepthEstimator::Create(dir_ / "m.ckpt", plain);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok());
  cv::Mat img(64, 128, CV_8UC3);
  cv::randu(img, 0, 255);
  auto ra = (*a)->Estimate(img), rb = (*b)->Estimate(img);
  ASSERT_TRUE(ra.ok() && rb.ok());
  // Reference: the module on the same preprocessed input (no resize at the model's size).
  auto input = *(*a)->Preprocess({img}, PixelOrder::kBgr);
  torch::NoGradGuard ng;
  auto ref = net_->forward(input)[0][0][0];
  auto got_a = torch::from_blob(ra->disparity.data, {64, 128});
  auto got_b = torch::from_blob(rb->disparity.data, {64, 128});
  EXPECT_LT(MaxRelativeError(got_a, ref), 1e-4);
  EXPECT_LT(MaxRelativeError(got_b, ref), 1e-5);
  auto depth = torch::from_blob(ra->depth.data, {64, 128});
  EXPECT_LT(MaxRelativeError(depth, DispToDepth(ref).depth), 1e-4);
}

TEST_F(RealModelTest, BatchEqualsOneByOne) {
  DepthEstimatorOptions o;
  o.max_batch = 2;
  auto est = *DepthEstimator::Create(dir_ / "m.ckpt", o);
  std::vector<cv::Mat> imgs;
  for (int i = 0; i < 3; ++i) {
    cv::Mat m(50 + 10 * i, 90 + 20 * i, CV_8UC3);
    cv::randu(m, 0, 255);
    imgs.push_back(m);
  }
  auto batch = est->EstimateBatch(imgs);
  ASSERT_TRUE(batch.ok());
  ASSERT_EQ(batch->size(), 3u);
  for (int i = 0; i < 3; ++i) {
    auto one = est->Estimate(imgs[i]);
    EXPECT_EQ((*batch)[i].depth.size(), imgs[i].size());
    EXPECT_LT(cv::norm((*batch)[i].depth, one->depth, cv::NORM_INF), 1e-3 * cv::norm(one->depth, cv::NORM_INF));
  }
}

TEST(DepthEstimatorCreateTest, MissingOrCorruptModel) {
  auto missing = DepthEstimator::Create("/nonexistent/m.ckpt");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  testing::TempDir dir;
  ASSERT_TRUE(WriteFileAtomic(dir / "bad.ckpt", "SCATCKPT\x01").ok());
  auto bad = DepthEstimator::Create(dir / "bad.ckpt");
  EXPECT_EQ(bad.status().code(), StatusCode::kDataLoss);
  DepthEstimatorOptions gpu;
  gpu.device = "cuda";
  if (!torch::cuda::is_available()) {
    EXPECT_EQ(DepthEstimator::Create(dir / "bad.ckpt", gpu).status().code(), StatusCode::kUnavailable);
  }
}

// Flip averaging (flip_averaged_model.h): the blend's edge ramps and middle mean by hand, and
// through the estimator the model sees each image with its mirror in one batch.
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

TEST(FlipAverageTest, EstimatorRunsTheImageAndItsMirrorInOneBatch) {
  auto model = std::make_shared<RedChannelModel>();
  DepthEstimatorOptions o;
  o.flip_average = true;  // (RedChannelModel: 128x64, red = disparity)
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
