// The probe's reference noise families (probe_noise.h): the list parser and the shape of
// each family's δ (grey: equal channels; shift: constant over the image; low8/low32:
// spatially smooth; gradient: the given tensor).
#include "trainer/adversarial/probe_noise.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace scat::adversarial {
namespace {

TEST(ParseProbeNoiseTest, WhiteComesFirstAndUnknownOrRepeatedNamesAreRefused) {
  auto f = ParseProbeNoise("low8, gradient,grey");
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(*f, (std::vector<std::string>{"white", "low8", "gradient", "grey"}));
  auto w = ParseProbeNoise("white");
  ASSERT_TRUE(w.ok());
  EXPECT_EQ(*w, std::vector<std::string>{"white"});
  auto empty = ParseProbeNoise("");
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(*empty, std::vector<std::string>{"white"});
  auto bad = ParseProbeNoise("grey,pink");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(), "unknown probe noise 'pink' (white, grey, shift, low8, low32, gradient)");
  auto twice = ParseProbeNoise("low8,low8");
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.status().message(), "probe noise 'low8' is named twice");
}

// Mean absolute difference between horizontally adjacent elements over the element RMS.
double Roughness(const torch::Tensor& d) {
  using torch::indexing::Slice;
  const auto dx = d.index({Slice(), Slice(), Slice(), Slice(1, torch::indexing::None)}) -
                  d.index({Slice(), Slice(), Slice(), Slice(torch::indexing::None, -1)});
  return dx.abs().mean().item<double>() / d.square().mean().sqrt().item<double>();
}

TEST(ProbeNoiseTest, EachFamilyHasItsShape) {
  torch::manual_seed(3);
  const auto x = torch::rand({4, 3, 64, 128});
  for (const auto& family : ProbeNoiseFamilies()) {
    if (family == "gradient") continue;
    auto d = ProbeNoise(family, x);
    ASSERT_TRUE(d.ok()) << family << ": " << d.status();
    EXPECT_EQ(d->sizes(), x.sizes()) << family;
  }
  auto grey = *ProbeNoise("grey", x);
  EXPECT_TRUE(torch::equal(grey.select(1, 0), grey.select(1, 1)));
  EXPECT_TRUE(torch::equal(grey.select(1, 0), grey.select(1, 2)));
  auto shift = *ProbeNoise("shift", x);
  EXPECT_EQ((shift - shift.select(2, 0).select(2, 0).unsqueeze(-1).unsqueeze(-1)).abs().max().item<float>(), 0.0f);
  EXPECT_GT(shift.select(1, 0).std().item<double>() + shift.select(1, 1).std().item<double>(), 0.0);
  // White noise: adjacent elements differ by about 2/sqrt(pi) = 1.13 RMS; upsampled noise by far less.
  const double white = Roughness(*ProbeNoise("white", x));
  const double low8 = Roughness(*ProbeNoise("low8", x));
  const double low32 = Roughness(*ProbeNoise("low32", x));
  EXPECT_NEAR(white, 1.13, 0.03);
  EXPECT_LT(low8, 0.25 * white);
  EXPECT_LT(low32, low8);
}

TEST(ProbeNoiseTest, GradientFamilyReturnsTheGradientAndNeedsOne) {
  const auto x = torch::rand({2, 3, 8, 8});
  const auto g = torch::randn({2, 3, 8, 8});
  auto d = ProbeNoise("gradient", x, g);
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(torch::equal(*d, g));
  auto missing = ProbeNoise("gradient", x);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(missing.status().message(), "probe noise 'gradient' needs the loss gradient with the frames' shape");
  auto unknown = ProbeNoise("pink", x);
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().message(), "unknown probe noise 'pink'");
}

// BatchAbsRel: median scaling makes a disparity off by a constant factor exact; a sample
// whose prediction is 10 % too far on half its pixels has the abs_rel those pixels give.
TEST(BatchAbsRelTest, MedianScaledMeanOverSamples) {
  const auto gt = torch::rand({2, 1, 8, 16}) * 30 + 2;
  auto exact = BatchAbsRel(0.25 / gt, gt);
  ASSERT_TRUE(exact.ok()) << exact.status();
  EXPECT_NEAR(*exact, 0.0, 1e-6);
  // Sample 1: pixels of the top half predicted 1.1x as far, the bottom half exact; the median
  // of the ratio gt/pred stays 1 (half the pixels ratio 1, half 1/1.1: the median picks 1 or
  // the mean of the two middle values), so abs_rel is about half of 0.1 plus the median's shift.
  auto disp = (1.0 / gt).clone();
  disp.index_put_({1, 0, torch::indexing::Slice(0, 4)}, disp.index({1, 0, torch::indexing::Slice(0, 4)}) / 1.1);
  auto half = BatchAbsRel(disp, gt);
  ASSERT_TRUE(half.ok());
  EXPECT_GT(*half, 0.02);
  EXPECT_LT(*half, 0.04);
  auto none = BatchAbsRel(disp, torch::zeros_like(gt));
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kInvalidArgument);
  auto shape = BatchAbsRel(disp.squeeze(1), gt);
  ASSERT_FALSE(shape.ok());
  EXPECT_EQ(shape.status().message(), "BatchAbsRel needs disparities (B, 1, h, w) and ground truth (B, 1, H, W)");
}

}  // namespace
}  // namespace scat::adversarial
