// The whole Monodepth2 loss against the original code's numbers (losses.json and the error
// maps in ../shared/data/monodepth2_reference): eval-mode networks, no tie-break noise.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "core/checkpoint/model_checkpoint.h"
#include "core/checkpoint/monodepth2_import.h"
#include "core/geometry/pose.h"
#include "core/io/file.h"
#include "core/io/npy.h"
#include "core/loss/monodepth_loss.h"
#include "tests/test_util.h"

namespace scat {
namespace {
using testing::MaxRelativeError;

constexpr double kTol = 1e-4;

std::string Ref(const std::string& name) { return testing::SharedDir() + "/data/monodepth2_reference/" + name; }

torch::Tensor Load(const std::string& name) {
  auto t = ReadNpy(Ref(name));
  EXPECT_TRUE(t.ok()) << t.status();
  return t.ok() ? *t : torch::Tensor();
}
torch::Tensor Color(const std::string& f, int s) { return Load("color_" + f + "_" + std::to_string(s) + ".npy").unsqueeze(0); }

double RelErr(double ours, double ref) { return std::abs(ours - ref) / std::abs(ref); }

TEST(Monodepth2LossParityTest, EveryScaleTheMapsAndTheTotal) {
  SCAT_REQUIRE_SHARED("data/monodepth2_reference");
  auto ckpt = ImportMonodepth2({Ref("encoder.pth"), Ref("depth.pth"), Ref("pose_encoder.pth"), Ref("pose.pth")});
  ASSERT_TRUE(ckpt.ok()) << ckpt.status();
  auto bundle = ModelFromCheckpoint(*ckpt, torch::kCPU);
  ASSERT_TRUE(bundle.ok()) << bundle.status();
  auto text = ReadFile(Ref("losses.json"));
  ASSERT_TRUE(text.ok());
  auto ref = nlohmann::json::parse(*text);

  torch::NoGradGuard ng;
  auto c_m1 = Color("-1", 0), c_0 = Color("+0", 0), c_p1 = Color("+1", 0);
  auto back = bundle->pose->forward(c_m1, c_0);
  auto fwd = bundle->pose->forward(c_0, c_p1);
  loss::LossInputs in;
  in.target = c_0;
  for (int s = 0; s < 4; ++s) in.target_pyramid.push_back(Color("+0", s));
  in.sources = {c_m1, c_p1};
  in.transforms = {TransformFromParameters(back.axisangle, back.translation, /*invert=*/true),
                   TransformFromParameters(fwd.axisangle, fwd.translation, /*invert=*/false)};
  in.K = Load("K.npy").unsqueeze(0);
  in.inv_K = Load("inv_K.npy").unsqueeze(0);
  in.disparities = bundle->depth->forward(c_0);
  loss::MonodepthLossOptions opt;
  opt.identity_noise = 0;  // the reference has no tie-break noise
  opt.keep_maps = true;
  auto out = loss::MonodepthLoss(in, opt);

  EXPECT_LT(MaxRelativeError(out.reprojection[0], Load("reprojection_0.npy")), kTol);
  EXPECT_LT(MaxRelativeError(out.identity[0], Load("identity_0.npy")), kTol);
  EXPECT_LT(MaxRelativeError(out.warped[0][0], Load("warped_-1_0.npy")), kTol);
  EXPECT_LT(MaxRelativeError(out.warped[1][0], Load("warped_+1_0.npy")), kTol);
  ASSERT_EQ(out.scales.size(), 4u);
  for (int s = 0; s < 4; ++s) {
    const auto& r = ref["scales"][std::to_string(s)];
    const auto& o = out.scales[s];
    EXPECT_LT(RelErr(o.min_reprojection.item<double>(), r["min_reprojection_mean"]), kTol) << "scale " << s;
    EXPECT_LT(RelErr(o.smoothness.item<double>(), r["smooth_loss"]), kTol) << "scale " << s;
    EXPECT_LT(RelErr(o.loss.item<double>(), r["loss"]), kTol) << "scale " << s;
    // A fraction of 122,880 pixels: ties decided by float rounding may move a few pixels.
    EXPECT_NEAR(o.identity_fraction, r["identity_selected_fraction"].get<double>(), 1e-4) << "scale " << s;
  }
  EXPECT_LT(RelErr(out.total.item<double>(), ref["total_loss"]), kTol);
}

}  // namespace
}  // namespace scat
