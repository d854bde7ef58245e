#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/model/depth_net.h"
#include "core/model/disp_to_depth.h"
#include "core/model/inference_depth_net.h"
#include "tests/test_util.h"

namespace scat {
namespace {
using testing::MaxRelativeError;

Architecture Arch(int layers, int w, int h, double kappa = 1.0, KappaForm form = KappaForm::kConstant) {
  Architecture a;
  a.num_layers = layers;
  a.width = w;
  a.height = h;
  a.kappa = kappa;
  a.kappa_form = form;
  return a;
}

// Random eval-mode batch-norm statistics so that BN is not the identity.
void RandomizeBatchNorm(torch::nn::Module& m) {
  torch::NoGradGuard ng;
  for (auto& sub : m.modules()) {
    if (auto* bn = sub->as<torch::nn::BatchNorm2d>()) {
      bn->running_mean.uniform_(-0.2, 0.2);
      bn->running_var.uniform_(0.5, 1.5);
      bn->weight.uniform_(0.5, 1.5);
      bn->bias.uniform_(-0.2, 0.2);
    }
  }
}

TEST(ArchitectureTest, ValidatesFields) {
  EXPECT_TRUE(Arch(18, 640, 192).Validate().ok());
  EXPECT_EQ(Arch(20, 640, 192).Validate().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Arch(18, 630, 192).Validate().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Arch(18, 640, 32).Validate().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Arch(18, 640, 192, 0.0).Validate().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Arch(50, 640, 192).EncoderChannels(4), 2048);
  EXPECT_EQ(Arch(18, 640, 192).EncoderChannels(4), 512);
}

TEST(DepthNetTest, OutputShapesAtSeveralResolutions) {
  torch::manual_seed(0);
  for (auto [w, h] : {std::pair{64, 64}, std::pair{128, 96}, std::pair{320, 96}}) {
    DepthNet net(Arch(18, w, h));
    net->eval();
    auto disp = net->forward(torch::rand({2, 3, h, w}));
    ASSERT_EQ(disp.size(), 4u);
    for (int s = 0; s < 4; ++s) {
      EXPECT_EQ(disp[s].sizes(), (std::vector<int64_t>{2, 1, h >> s, w >> s})) << w << "x" << h << " s" << s;
      EXPECT_GT(disp[s].min().item<float>(), 0.f);
      EXPECT_LT(disp[s].max().item<float>(), 1.f);
    }
  }
}

TEST(DepthNetTest, ResNet50HasMonodepth2Channels) {
  DepthNet net(Arch(50, 64, 64));
  EXPECT_EQ(net->encoder->num_ch_enc(), (std::vector<int>{64, 256, 512, 1024, 2048}));
  net->eval();
  auto disp = net->forward(torch::rand({1, 3, 64, 64}));
  EXPECT_EQ(disp[0].sizes(), (std::vector<int64_t>{1, 1, 64, 64}));
  // Parameter count of torchvision ResNet-50 without fc: 23,508,032.
  int64_t n = 0;
  for (auto& p : net->encoder->parameters()) n += p.numel();
  EXPECT_EQ(n, 23508032);
}

TEST(DepthNetTest, ResNet18ParameterCountsMatchMonodepth2) {
  DepthNet net(Arch(18, 640, 192));
  int64_t enc = 0, dec = 0;
  for (auto& p : net->encoder->parameters()) enc += p.numel();
  for (auto& p : net->decoder->parameters()) dec += p.numel();
  EXPECT_EQ(enc, 11176512);  // torchvision ResNet-18 minus its 513,000-parameter fc
  EXPECT_EQ(dec, 3152724);   // Monodepth2 DepthDecoder(num_ch_enc, scales 0..3), counted by hand
}

// κ scales exactly the skips: a κ decoder on features f equals a κ = 1 decoder on features
// whose skip levels were multiplied by the skip factor beforehand.
TEST(DepthNetTest, KappaScalesTheSkipsAndOnlyThem) {
  torch::manual_seed(1);
  auto check = [](KappaForm form) {
    Architecture plain = Arch(18, 128, 64, 1.0), scaled = Arch(18, 128, 64, 0.5, form);
    ResnetEncoder enc(18, 1);
    DepthDecoder d1(enc->num_ch_enc(), plain), dk(enc->num_ch_enc(), scaled);
    {
      torch::NoGradGuard ng;
      auto src = d1->parameters();
      auto dst = dk->parameters();
      for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
    }
    enc->eval();
    auto f = enc->forward(torch::rand({1, 3, 64, 128}));
    auto f_scaled = f;
    for (int stage = 1; stage <= 4; ++stage) f_scaled[stage - 1] = f[stage - 1] * scaled.SkipFactor(stage);
    auto out_k = dk->forward(f);
    auto out_manual = d1->forward(f_scaled);
    auto out_plain = d1->forward(f);
    for (int s = 0; s < 4; ++s) {
      EXPECT_LT(MaxRelativeError(out_k[s], out_manual[s]), 1e-5);
      EXPECT_GT((out_k[s] - out_plain[s]).abs().max().item<float>(), 1e-4) << "κ changed nothing at scale " << s;
    }
  };
  check(KappaForm::kConstant);
  check(KappaForm::kPerLevel);
}

TEST(DepthNetTest, SkipFactorForms) {
  Architecture c = Arch(18, 64, 64, 0.7, KappaForm::kConstant);
  Architecture p = Arch(18, 64, 64, 0.7, KappaForm::kPerLevel);
  for (int i = 1; i <= 4; ++i) EXPECT_DOUBLE_EQ(c.SkipFactor(i), 0.7);
  EXPECT_DOUBLE_EQ(p.SkipFactor(1), 1.0);         // outermost skip (f0): κ^0
  EXPECT_NEAR(p.SkipFactor(4), 0.343, 1e-12);     // innermost skip (f3): κ^3
}

TEST(DepthNetTest, KappaOneEqualsUnscaledNetwork) {
  torch::manual_seed(2);
  DepthNet a(Arch(18, 64, 64, 1.0)), b(Arch(18, 64, 64, 1.0, KappaForm::kPerLevel));
  {
    torch::NoGradGuard ng;
    auto pa = a->parameters(), pb = b->parameters();
    for (size_t i = 0; i < pa.size(); ++i) pb[i].copy_(pa[i]);
  }
  a->eval();
  b->eval();
  auto x = torch::rand({1, 3, 64, 64});
  EXPECT_TRUE(torch::equal(a->forward(x)[0], b->forward(x)[0]));
}

TEST(DispToDepthTest, HandComputedValues) {
  auto r = DispToDepth(torch::tensor({0.0, 1.0, 0.5}, torch::kFloat64), 0.1, 100.0);
  // min_disp 0.01, max_disp 10: scaled = 0.01 + 9.99·disp
  EXPECT_NEAR(r.depth[0].item<double>(), 100.0, 1e-9);
  EXPECT_NEAR(r.depth[1].item<double>(), 0.1, 1e-9);
  EXPECT_NEAR(r.scaled_disp[2].item<double>(), 0.01 + 9.99 * 0.5, 1e-9);
  EXPECT_NEAR(r.depth[2].item<double>(), 1.0 / 5.005, 1e-9);
}

TEST(PoseNetTest, ShapesAndSixChannelStem) {
  PoseNet net(18);
  EXPECT_EQ(net->encoder->encoder->conv1->weight.sizes(), (std::vector<int64_t>{64, 6, 7, 7}));
  net->eval();
  auto p = net->forward(torch::rand({3, 3, 64, 96}), torch::rand({3, 3, 64, 96}));
  EXPECT_EQ(p.axisangle.sizes(), (std::vector<int64_t>{3, 1, 3}));
  EXPECT_EQ(p.translation.sizes(), (std::vector<int64_t>{3, 1, 3}));
}

// The fast path computes the same function as the module.
TEST(InferenceDepthNetTest, EqualsModuleWithinTolerance) {
  torch::manual_seed(3);
  struct Case { int layers; double kappa; KappaForm form; int w, h; };
  for (const Case& c : {Case{18, 1.0, KappaForm::kConstant, 128, 64}, Case{18, 0.7, KappaForm::kConstant, 96, 64},
                        Case{18, 0.7, KappaForm::kPerLevel, 64, 96}, Case{50, 1.0, KappaForm::kConstant, 64, 64}}) {
    DepthNet net(Arch(c.layers, c.w, c.h, c.kappa, c.form));
    RandomizeBatchNorm(*net);
    net->eval();
    InferenceDepthNet fast(net, /*all_scales=*/true);
    auto x = torch::rand({2, 3, c.h, c.w});
    torch::NoGradGuard ng;
    auto ref = net->forward(x);
    auto got = fast.forward(x);
    ASSERT_EQ(got.size(), 4u);
    for (int s = 0; s < 4; ++s) {
      EXPECT_EQ(got[s].sizes(), ref[s].sizes());
      EXPECT_LT(MaxRelativeError(got[s], ref[s]), 1e-4) << "R" << c.layers << " κ" << c.kappa << " scale " << s;
    }
    InferenceDepthNet only0(net);
    auto g0 = only0.forward(x);
    ASSERT_EQ(g0.size(), 1u);
    EXPECT_LT(MaxRelativeError(g0[0], ref[0]), 1e-4);
  }
}

}  // namespace
}  // namespace scat
