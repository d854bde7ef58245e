// Numerical parity with the original Monodepth2 code, on its own reference weights and
// real KITTI frames (../shared/data/monodepth2_reference, see its README).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/checkpoint/model_checkpoint.h"
#include "core/checkpoint/monodepth2_import.h"
#include "core/geometry/pose.h"
#include "core/geometry/warp.h"
#include "core/io/npy.h"
#include "core/model/disp_to_depth.h"
#include "core/model/inference_depth_net.h"
#include "tests/test_util.h"

namespace scat {
namespace {
using testing::MaxRelativeError;
namespace F = torch::nn::functional;

constexpr double kTol = 1e-4;  // max |ours − reference| / max |reference|

std::string Ref(const std::string& name) { return testing::SharedDir() + "/data/monodepth2_reference/" + name; }

torch::Tensor Load(const std::string& name) {
  auto t = ReadNpy(Ref(name));
  EXPECT_TRUE(t.ok()) << t.status();
  return t.ok() ? *t : torch::Tensor();
}

Monodepth2Files ReferenceFiles() {
  return {Ref("encoder.pth"), Ref("depth.pth"), Ref("pose_encoder.pth"), Ref("pose.pth")};
}

class Monodepth2ParityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!testing::HaveShared("data/monodepth2_reference")) return;
    auto ckpt = ImportMonodepth2(ReferenceFiles());
    ASSERT_TRUE(ckpt.ok()) << ckpt.status();
    ckpt_ = new Checkpoint(*ckpt);
    auto b = ModelFromCheckpoint(*ckpt, torch::kCPU);
    ASSERT_TRUE(b.ok()) << b.status();
    bundle_ = new ModelBundle(*b);
  }
  static void TearDownTestSuite() {
    delete bundle_;
    delete ckpt_;
    bundle_ = nullptr;
    ckpt_ = nullptr;
  }
  void SetUp() override { SCAT_REQUIRE_SHARED("data/monodepth2_reference"); }

  static torch::Tensor Color(const std::string& f, int s) { return Load("color_" + f + "_" + std::to_string(s) + ".npy").unsqueeze(0); }

  static Checkpoint* ckpt_;
  static ModelBundle* bundle_;
};
Checkpoint* Monodepth2ParityTest::ckpt_ = nullptr;
ModelBundle* Monodepth2ParityTest::bundle_ = nullptr;

TEST_F(Monodepth2ParityTest, ImportReadsArchitectureFromTheFiles) {
  const auto& m = ckpt_->metadata;
  EXPECT_EQ(m.architecture.num_layers, 18);
  EXPECT_EQ(m.architecture.width, 640);
  EXPECT_EQ(m.architecture.height, 192);
  EXPECT_EQ(m.architecture.kappa, 1.0);
  EXPECT_TRUE(m.has_pose);
  EXPECT_EQ(m.training_mode, "imported");
  EXPECT_EQ(m.depth_scale, 1.0);  // use_stereo False
}

TEST_F(Monodepth2ParityTest, DisparitiesAtAllScalesAndDepth) {
  torch::NoGradGuard ng;
  auto x = Color("+0", 0);
  auto disp = bundle_->depth->forward(x);
  InferenceDepthNet fast(bundle_->depth, /*all_scales=*/true);
  auto disp_fast = fast.forward(x);
  for (int s = 0; s < 4; ++s) {
    auto ref = Load("disp_" + std::to_string(s) + ".npy");
    EXPECT_LT(MaxRelativeError(disp[s], ref), kTol) << "scale " << s;
    EXPECT_LT(MaxRelativeError(disp_fast[s], ref), kTol) << "fast path, scale " << s;
  }
  auto depth = DispToDepth(disp[0], 0.1, 100.0).depth;
  EXPECT_LT(MaxRelativeError(depth, Load("depth_0.npy")), kTol);
}

TEST_F(Monodepth2ParityTest, PoseAxisAngleTranslationAndTransforms) {
  torch::NoGradGuard ng;
  auto c_m1 = Color("-1", 0), c_0 = Color("+0", 0), c_p1 = Color("+1", 0);
  auto back = bundle_->pose->forward(c_m1, c_0);  // [I_-1, I_0]
  auto fwd = bundle_->pose->forward(c_0, c_p1);   // [I_0, I_+1]
  EXPECT_LT(MaxRelativeError(back.axisangle, Load("axisangle_-1.npy")), kTol);
  EXPECT_LT(MaxRelativeError(back.translation, Load("translation_-1.npy")), kTol);
  EXPECT_LT(MaxRelativeError(fwd.axisangle, Load("axisangle_+1.npy")), kTol);
  EXPECT_LT(MaxRelativeError(fwd.translation, Load("translation_+1.npy")), kTol);
  auto T_m1 = TransformFromParameters(back.axisangle, back.translation, /*invert=*/true);
  auto T_p1 = TransformFromParameters(fwd.axisangle, fwd.translation, /*invert=*/false);
  EXPECT_LT(MaxRelativeError(T_m1, Load("T_-1.npy")), kTol);
  EXPECT_LT(MaxRelativeError(T_p1, Load("T_+1.npy")), kTol);
}

TEST_F(Monodepth2ParityTest, WarpedImagesAtScalesZeroAndThree) {
  torch::NoGradGuard ng;
  auto K = Load("K.npy").unsqueeze(0), invK = Load("inv_K.npy").unsqueeze(0);
  auto disp = bundle_->depth->forward(Color("+0", 0));
  for (const std::string f : {"-1", "+1"}) {
    auto T = Load("T_" + f + ".npy").unsqueeze(0);
    for (int s : {0, 3}) {
      auto up = F::interpolate(disp[s], F::InterpolateFuncOptions()
                                            .size(std::vector<int64_t>{192, 640})
                                            .mode(torch::kBilinear)
                                            .align_corners(false));
      auto depth = DispToDepth(up, 0.1, 100.0).depth;
      auto warped = WarpImage(Color(f, 0), depth, T, K, invK);
      EXPECT_LT(MaxRelativeError(warped, Load("warped_" + f + "_" + std::to_string(s) + ".npy")), kTol)
          << "source " << f << " scale " << s;
    }
  }
}

// Export to torch.save zip files and import them again: every tensor survives bit-exactly.
TEST_F(Monodepth2ParityTest, ExportImportRoundTripThroughPth) {
  testing::TempDir dir;
  ASSERT_TRUE(ExportMonodepth2(*ckpt_, dir.path()).ok());
  auto again = ImportMonodepth2({dir / "encoder.pth", dir / "depth.pth", dir / "pose_encoder.pth", dir / "pose.pth"});
  ASSERT_TRUE(again.ok()) << again.status();
  ASSERT_EQ(again->tensors.size(), ckpt_->tensors.size());
  for (size_t i = 0; i < ckpt_->tensors.size(); ++i) {
    EXPECT_EQ(again->tensors[i].first, ckpt_->tensors[i].first);
    EXPECT_TRUE(torch::equal(again->tensors[i].second, ckpt_->tensors[i].second)) << ckpt_->tensors[i].first;
  }
  EXPECT_EQ(again->metadata.architecture.width, 640);
}

TEST(Monodepth2ImportTest, RejectsMissingAndMismatchedFiles) {
  SCAT_REQUIRE_SHARED("data/monodepth2_reference");
  auto missing = ImportMonodepth2({"/nonexistent/encoder.pth", Ref("depth.pth"), "", ""});
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  // A pose file given as the depth decoder: keys do not fit.
  auto swapped = ImportMonodepth2({Ref("encoder.pth"), Ref("pose.pth"), "", ""});
  EXPECT_EQ(swapped.status().code(), StatusCode::kFailedPrecondition) << swapped.status();
  auto half = ImportMonodepth2({Ref("encoder.pth"), Ref("depth.pth"), Ref("pose_encoder.pth"), ""});
  EXPECT_EQ(half.status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace scat
