// MixedPrecisionScope: inside a bf16 scope LibTorch's autocast runs convolutions in bfloat16
// while the weights (and their gradients) stay float32; an fp32 scope changes nothing; the
// previous autocast state comes back when a scope ends, nested or not.
#include "core/model/mixed_precision.h"

#include <ATen/autocast_mode.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

namespace scat {
namespace {

TEST(MixedPrecisionScopeTest, Bf16ScopeRunsConvolutionsInBfloat16AndKeepsFloatWeights) {
  torch::manual_seed(0);
  torch::nn::Conv2d conv(torch::nn::Conv2dOptions(3, 8, 3).padding(1));
  auto x = torch::rand({2, 3, 16, 16});
  const auto reference = conv(x);
  torch::Tensor y;
  {
    MixedPrecisionScope scope(Precision::kBFloat16, torch::kCPU);
    EXPECT_TRUE(at::autocast::is_cpu_enabled());
    y = conv(x);
  }
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
  EXPECT_EQ(y.scalar_type(), torch::kBFloat16);
  EXPECT_EQ(reference.scalar_type(), torch::kFloat);
  // bfloat16 keeps 8 significant bits: agreement to about 1 % of the output's range.
  const double range = reference.abs().max().item<double>();
  EXPECT_LT((y.to(torch::kFloat) - reference).abs().max().item<double>(), 0.02 * range);
  EXPECT_GT((y.to(torch::kFloat) - reference).abs().max().item<double>(), 0.0);  // it did run in bf16
  y.to(torch::kFloat).sum().backward();
  EXPECT_EQ(conv->weight.scalar_type(), torch::kFloat);
  ASSERT_TRUE(conv->weight.grad().defined());
  EXPECT_EQ(conv->weight.grad().scalar_type(), torch::kFloat);
}

TEST(MixedPrecisionScopeTest, Fp32ScopeChangesNothing) {
  torch::manual_seed(0);
  torch::nn::Conv2d conv(torch::nn::Conv2dOptions(3, 4, 3));
  auto x = torch::rand({1, 3, 8, 8});
  const auto reference = conv(x);
  MixedPrecisionScope scope(Precision::kFloat32, torch::kCPU);
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
  const auto y = conv(x);
  EXPECT_EQ(y.scalar_type(), torch::kFloat);
  EXPECT_TRUE(torch::equal(y, reference));
}

TEST(MixedPrecisionScopeTest, NestedScopesRestoreTheOuterState) {
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
  {
    MixedPrecisionScope outer(Precision::kBFloat16, torch::kCPU);
    {
      MixedPrecisionScope inner(Precision::kBFloat16, torch::kCPU);
      EXPECT_TRUE(at::autocast::is_cpu_enabled());
    }
    EXPECT_TRUE(at::autocast::is_cpu_enabled());  // still inside the outer scope
    EXPECT_EQ(at::autocast::get_autocast_cpu_dtype(), torch::kBFloat16);
  }
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
}

}  // namespace
}  // namespace scat
