// The stem max pool's CPU kernel against LibTorch's max_pool2d(3, 2, 1): same values, same
// argmax (ties and NaN resolved the same way), hence the same gradients, to the bit.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <limits>

#include "core/model/max_pool.h"

namespace scat {
namespace {

void ExpectSameAsLibTorch(const torch::Tensor& input) {
  auto a = input.clone().requires_grad_(true), b = input.clone().requires_grad_(true);
  auto ya = MaxPool3x3Stride2(a);
  auto yb = torch::max_pool2d(b, 3, 2, 1);
  ASSERT_EQ(ya.sizes(), yb.sizes());
  EXPECT_TRUE(torch::equal(ya.isnan(), yb.isnan()));
  EXPECT_TRUE(torch::equal(torch::nan_to_num(ya.detach()), torch::nan_to_num(yb.detach())));
  auto g = torch::rand(ya.sizes());
  ya.backward(g);
  yb.backward(g);
  EXPECT_TRUE(torch::equal(a.grad(), b.grad())) << "max |diff| " << (a.grad() - b.grad()).abs().max().item<double>();
}

TEST(MaxPoolTest, SameValuesAndGradientsAsLibTorchForEvenAndOddSizes) {
  torch::manual_seed(1);
  for (auto [h, w] : {std::pair{12, 16}, std::pair{13, 17}, std::pair{1, 5}, std::pair{2, 2}, std::pair{96, 320}})
    ExpectSameAsLibTorch(torch::randn({2, 3, h, w}));
}

TEST(MaxPoolTest, TiesGoToTheFirstMaximumInWindowOrder) {
  // Values in {0, 0.25, ..., 1}: most windows hold several equal maxima, and overlapping
  // windows send several gradients to one pixel.
  torch::manual_seed(2);
  ExpectSameAsLibTorch(torch::randint(0, 5, {2, 4, 11, 14}).to(torch::kFloat) / 4);
  ExpectSameAsLibTorch(torch::zeros({1, 2, 7, 9}));
  // A hand-made case: a plateau of 1s; output (0, 0) covers rows 0-1, columns 0-1 and picks
  // (0, 0), output (0, 1) covers columns 1-3 and picks (0, 1).
  auto x = torch::ones({1, 1, 2, 4}).requires_grad_(true);
  auto y = MaxPool3x3Stride2(x);
  y.backward(torch::tensor({10.0f, 1.0f}).view({1, 1, 1, 2}));
  EXPECT_EQ(x.grad()[0][0][0][0].item<float>(), 10.0f);
  EXPECT_EQ(x.grad()[0][0][0][1].item<float>(), 1.0f);
  EXPECT_EQ(x.grad().sum().item<float>(), 11.0f);
}

TEST(MaxPoolTest, NanAndInfinityAreHandledAsLibTorchDoes) {
  auto x = torch::randn({1, 2, 9, 10});
  x[0][0][4][4] = std::numeric_limits<float>::quiet_NaN();
  x[0][1][3][5] = -std::numeric_limits<float>::infinity();
  x[0][1][0].fill_(-std::numeric_limits<float>::infinity());
  ExpectSameAsLibTorch(x);
}

TEST(MaxPoolTest, ViewsAndOtherLayoutsTakeLibTorchsPath) {
  auto x = torch::randn({2, 8, 10, 12}).contiguous(c10::MemoryFormat::ChannelsLast);
  EXPECT_TRUE(torch::equal(MaxPool3x3Stride2(x), torch::max_pool2d(x, 3, 2, 1)));
}

}  // namespace
}  // namespace scat
