// The signal self-supervised training follows, through the trainer's own data path (KITTI
// layout, calibration, Lanczos resize, flip, Collate) and loss (MonodepthLoss): on TinyCity,
// the true depth with the true camera motion (poses.txt) and the stereo transform gives a
// clearly lower minimum reprojection error than a constant depth, a doubled depth or no
// motion. A trained network should move towards it; what it reaches is in docs/training.md.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/kitti/layout.h"
#include "core/kitti/poses.h"
#include "core/loss/monodepth_loss.h"
#include "core/synth/scene.h"
#include "tests/test_util.h"
#include "tests/trainer/exact_depth_options.h"
#include "trainer/data/dataset.h"
#include "trainer/data/samples.h"

namespace scat::train {
namespace {

const char* kDrive = "2000_01_01/2000_01_01_drive_0001_sync";

torch::Tensor Matrix(const kitti::Mat34& m) {
  auto t = torch::eye(4, torch::kFloat64);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) t[r][c] = m[r * 4 + c];
  return t.to(torch::kFloat32);
}

// Sigmoid disparities (disp_to_depth with 0.1..100) of `depth`, per scale.
std::vector<torch::Tensor> Disparities(const torch::Tensor& depth) {
  std::vector<torch::Tensor> out{(1.0 / depth.clamp(0.1, 100.0) - 0.01) / (10.0 - 0.01)};
  for (int s = 1; s < 4; ++s) out.push_back(torch::avg_pool2d(out.back(), 2));
  return out;
}

TEST(LossSignalTest, TrueDepthAndMotionExplainTinyCityBatches) {
  torch::set_num_threads(1);
  torch::manual_seed(0);
  testing::TempDir dir;
  const std::string root = dir / "data";
  auto r = testing::Exec(testing::BinDir() + "/scat-synth --output " + root +
                         " --sequences 1 --frames 6 --width 192 --height 64 --min-speed 0.8 --seed 4");
  ASSERT_EQ(r.code, 0) << r.output;
  auto poses = kitti::ReadPoses(kitti::PosesPath(root, kDrive));
  ASSERT_TRUE(poses.ok()) << poses.status();
  const std::vector<int> ids = {0, -1, 1, kStereoFrameId};
  const double baseline = 0.1, units = baseline / synth::kStereoBaselineM;  // depth units per metre
  std::vector<kitti::SplitEntry> entries;
  for (int f = 1; f <= 4; ++f) entries.push_back({kDrive, f, 'l'});
  auto list = KittiSamples(root, entries, ids, baseline);
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_EQ(list->samples.size(), 4u);
  for (double flip : {0.0, 1.0}) {
    MonoDataset ds(*list, testing::ExactDepthOptions(192, 64, flip));
    std::vector<Sample> samples;
    std::vector<torch::Tensor> motion[2];  // per temporal source, per sample
    for (size_t i = 0; i < ds.size(); ++i) {
      auto s = ds.Get(i, 0);
      ASSERT_TRUE(s.ok()) << s.status();
      samples.push_back(*s);
      const int f = entries[i].frame;
      for (int k = 0; k < 2; ++k) {
        auto T = Matrix(kitti::Compose(kitti::InverseRigid((*poses)[f + ids[k + 1]]), (*poses)[f]));
        T.index_put_({torch::indexing::Slice(0, 3), 3}, T.index({torch::indexing::Slice(0, 3), 3}) * units);
        if (flip) {  // a mirrored image sees the mirrored motion: M = F·T·F, F = diag(−1, 1, 1, 1)
          auto F = torch::diag(torch::tensor({-1.0f, 1.0f, 1.0f, 1.0f}));
          T = F.matmul(T).matmul(F);
        }
        motion[k].push_back(T);
      }
    }
    auto batch = Collate(samples);
    ASSERT_TRUE(batch.ok()) << batch.status();
    loss::LossInputs in;
    in.target = batch->frames.select(1, 0);
    in.target_pyramid = batch->target_pyramid;
    in.K = batch->K;
    in.inv_K = batch->inv_K;
    for (int k = 1; k <= 3; ++k) in.sources.push_back(batch->frames.select(1, k));
    const auto gt = batch->depth_gt;
    const auto depth = torch::where(gt > 0, gt * units, torch::full_like(gt, 100.0));  // sky: far
    loss::MonodepthLossOptions lo;
    lo.identity_noise = 0;
    auto error = [&](const torch::Tensor& d, bool still) {
      in.disparities = Disparities(d);
      in.transforms.clear();
      for (int k = 0; k < 2; ++k) in.transforms.push_back(still ? torch::eye(4).expand({4, 4, 4}) : torch::stack(motion[k]));
      in.transforms.push_back(batch->stereo_T);
      if (still) in.transforms.back() = torch::eye(4).expand({4, 4, 4});
      return loss::MonodepthLoss(in, lo).scales[0].min_reprojection.item<double>();
    };
    const double truth = error(depth, false), flat = error(torch::full_like(depth, 10 * units), false),
                 doubled = error(depth * 2, false), still = error(depth, true);
    std::printf("flip %.0f: min reprojection true %.4f | 10 m %.4f, depth x2 %.4f, no motion %.4f\n", flip, truth, flat,
                doubled, still);
    EXPECT_LT(truth, 0.035);
    for (double wrong : {flat, doubled, still}) EXPECT_LT(truth * 1.4, wrong);
  }
}

}  // namespace
}  // namespace scat::train
