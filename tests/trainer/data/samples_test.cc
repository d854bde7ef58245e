// Sample lists (KITTI layout on the real clip, a video folder), augmentation draws, the
// dataset's tensors and the loader's order.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>

#include "core/io/file.h"
#include "tests/test_util.h"
#include "trainer/data/augment.h"
#include "trainer/data/dataset.h"
#include "trainer/data/loader.h"
#include "trainer/data/samples.h"

namespace scat::train {
namespace {

const char* kClip = "data/kitti_raw_clip";
const char* kDrive = "2011_09_26/2011_09_26_drive_clip_sync";

std::string ClipRoot() { return testing::SharedDir() + "/" + kClip; }

TEST(KittiSamplesTest, RealClipTripletsSkipTheEndsAndReadP_rect_02) {
  SCAT_REQUIRE_SHARED(kClip);
  std::vector<kitti::SplitEntry> entries;
  for (int f = 0; f < 20; ++f) entries.push_back({kDrive, f, 'l'});
  auto list = KittiSamples(ClipRoot(), entries, DefaultFrameIds());
  ASSERT_TRUE(list.ok()) << list.status();
  EXPECT_EQ(list->samples.size(), 18u);  // frames 0 and 19 lack a neighbour
  EXPECT_EQ(list->skipped_missing_neighbours, 2);
  const auto& s = list->samples.front();
  ASSERT_EQ(s.frames.size(), 3u);
  EXPECT_NE(s.frames[0].find("0000000001.png"), std::string::npos);
  EXPECT_NE(s.frames[1].find("0000000000.png"), std::string::npos);
  EXPECT_NE(s.frames[2].find("0000000002.png"), std::string::npos);
  // P_rect_02 of 2011_09_26: fx 721.5377 over 1242 px, fy 721.5377 over 375 px.
  EXPECT_NEAR(s.intrinsics.fx, 721.5377 / 1242, 1e-4);
  EXPECT_NEAR(s.intrinsics.fy, 721.5377 / 375, 1e-4);
  EXPECT_NEAR(s.intrinsics.cx, 609.5593 / 1242, 1e-4);
  EXPECT_NEAR(s.intrinsics.cy, 172.854 / 375, 1e-4);
}

TEST(KittiSamplesTest, MissingTargetAndCalibrationAreNamed) {
  SCAT_REQUIRE_SHARED(kClip);
  auto missing = KittiSamples(ClipRoot(), {{kDrive, 500, 'l'}}, DefaultFrameIds());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("0000000500.png"), std::string::npos) << missing.status();
  auto no_calib = KittiSamples(ClipRoot(), {{"2011_01_01/2011_01_01_drive_0001_sync", 3, 'l'}}, DefaultFrameIds());
  EXPECT_EQ(no_calib.status().code(), StatusCode::kNotFound);
  auto bad_ids = KittiSamples(ClipRoot(), {{kDrive, 3, 'l'}}, {-1, 0, 1});
  EXPECT_EQ(bad_ids.status().code(), StatusCode::kInvalidArgument);
}

TEST(VideoFolderSamplesTest, SortedFramesAndPixelIntrinsics) {
  testing::TempDir dir;
  for (int i = 0; i < 5; ++i) {
    cv::Mat img(64, 96, CV_8UC3, cv::Scalar(i * 40, 10, 200));
    cv::imwrite(dir / ("frame_" + std::to_string(i) + ".png"), img);
  }
  ASSERT_TRUE(WriteFileAtomic(dir / "intrinsics.txt", "# fx fy cx cy width height\n48 64 48 32 96 64\n").ok());
  auto list = VideoFolderSamples(dir.path(), dir / "intrinsics.txt", DefaultFrameIds());
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_EQ(list->samples.size(), 3u);
  EXPECT_EQ(list->skipped_missing_neighbours, 2);
  EXPECT_NE(list->samples[0].frames[0].find("frame_1.png"), std::string::npos);
  EXPECT_NEAR(list->samples[0].intrinsics.fx, 0.5, 1e-12);
  EXPECT_NEAR(list->samples[0].intrinsics.fy, 1.0, 1e-12);
  EXPECT_NEAR(list->samples[0].intrinsics.cx, 0.5, 1e-12);
  ASSERT_TRUE(WriteFileAtomic(dir / "bad.txt", "48 64 48\n").ok());
  auto bad = VideoFolderSamples(dir.path(), dir / "bad.txt", DefaultFrameIds());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
}

// Several drives side by side (one scat-video-frames output each): every subfolder's frames,
// its own intrinsics, and no sample whose neighbours come from two drives.
TEST(VideoFolderSamplesTest, SubfoldersAreSeparateDrivesWithTheirOwnIntrinsics) {
  testing::TempDir dir;
  for (const char* drive : {"a", "b"}) {
    std::filesystem::create_directories(dir / drive);
    for (int i = 0; i < 4; ++i) {
      cv::Mat img(64, 96, CV_8UC3, cv::Scalar(i * 40, 10, 200));
      cv::imwrite(dir / (std::string(drive) + "/" + std::to_string(i) + ".png"), img);
    }
  }
  ASSERT_TRUE(WriteFileAtomic(dir / "a/intrinsics.txt", "48 64 48 32 96 64\n").ok());
  ASSERT_TRUE(WriteFileAtomic(dir / "fallback.txt", "24 32 48 32 96 64\n").ok());  // b has none
  auto list = VideoFolderSamples(dir.path(), dir / "fallback.txt", DefaultFrameIds());
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_EQ(list->samples.size(), 4u);  // frames 1 and 2 of each drive
  EXPECT_EQ(list->skipped_missing_neighbours, 4);
  EXPECT_EQ(list->samples[0].label, "a/1.png");
  EXPECT_EQ(list->samples[2].label, "b/1.png");
  for (size_t i = 0; i < 4; ++i) {
    const std::string drive = i < 2 ? "/a/" : "/b/";
    for (const auto& f : list->samples[i].frames) EXPECT_NE(f.find(drive), std::string::npos) << f;
  }
  EXPECT_NEAR(list->samples[1].intrinsics.fx, 0.5, 1e-12);
  EXPECT_NEAR(list->samples[3].intrinsics.fx, 0.25, 1e-12);
  testing::TempDir empty;
  std::filesystem::create_directories(empty / "sub");
  auto none = VideoFolderSamples(empty.path(), empty / "intrinsics.txt", DefaultFrameIds());
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound);
  EXPECT_NE(none.status().message().find("subfolders"), std::string::npos) << none.status();
}

TEST(AugmentTest, DrawsDependOnlyOnSeedEpochAndIndex) {
  AugmentOptions o;
  auto a = SampleRng(7, 2, 11), b = SampleRng(7, 2, 11), c = SampleRng(7, 3, 11);
  auto da = DrawAugment(o, a), db = DrawAugment(o, b), dc = DrawAugment(o, c);
  EXPECT_EQ(da.brightness, db.brightness);
  EXPECT_EQ(da.order, db.order);
  EXPECT_NE(da.brightness, dc.brightness);
  // Over many draws: jitter and flip at about half, factors inside their ranges.
  int jitter = 0, flip = 0;
  for (int i = 0; i < 2000; ++i) {
    auto rng = SampleRng(1, 0, i);
    auto d = DrawAugment(o, rng);
    jitter += d.jitter;
    flip += d.flip;
    EXPECT_GE(d.brightness, 0.8);
    EXPECT_LE(d.brightness, 1.2);
    EXPECT_GE(d.hue, -0.1);
    EXPECT_LE(d.hue, 0.1);
  }
  EXPECT_NEAR(jitter / 2000.0, 0.5, 0.05);
  EXPECT_NEAR(flip / 2000.0, 0.5, 0.05);
}

TEST(AugmentTest, EachAdjustmentMatchesItsDefinition) {
  cv::Mat img(4, 4, CV_32FC3, cv::Scalar(0.2, 0.4, 0.6));  // RGB
  AugmentDraw d;
  d.jitter = true;
  d.order = {0, 1, 2, 3};
  d.brightness = 1.1;
  d.contrast = 1.0;
  d.saturation = 1.0;
  d.hue = 0.0;
  cv::Mat b = img.clone();
  ApplyColorJitter(d, b);
  EXPECT_NEAR(b.at<cv::Vec3f>(0, 0)[0], 0.22, 1e-6);
  EXPECT_NEAR(b.at<cv::Vec3f>(0, 0)[2], 0.66, 1e-6);
  // Saturation 0 gives the grey level 0.299 R + 0.587 G + 0.114 B in every channel.
  d.brightness = 1.0;
  d.saturation = 0.0;
  cv::Mat g = img.clone();
  ApplyColorJitter(d, g);
  const float grey = 0.299f * 0.2f + 0.587f * 0.4f + 0.114f * 0.6f;
  EXPECT_NEAR(g.at<cv::Vec3f>(1, 1)[0], grey, 1e-5);
  EXPECT_NEAR(g.at<cv::Vec3f>(1, 1)[1], grey, 1e-5);
  // A hue shift of a full turn is the identity; half a turn moves red to cyan.
  d.saturation = 1.0;
  d.hue = 0.5;
  cv::Mat red(2, 2, CV_32FC3, cv::Scalar(1, 0, 0));
  ApplyColorJitter(d, red);
  EXPECT_NEAR(red.at<cv::Vec3f>(0, 0)[0], 0.0, 1e-5);
  EXPECT_NEAR(red.at<cv::Vec3f>(0, 0)[1], 1.0, 1e-5);
  EXPECT_NEAR(red.at<cv::Vec3f>(0, 0)[2], 1.0, 1e-5);
}

TEST(AugmentTest, CameraLookOffDrawsNothingMoreAndOnStaysInRange) {
  // Off (the default): the engine is left exactly where Monodepth2's draws leave it, so
  // the draws after it (the da mode's corruption) are unchanged.
  AugmentOptions off, on;
  on.noise_prob = 0.5;
  auto a = SampleRng(3, 1, 5), b = SampleRng(3, 1, 5), c = SampleRng(3, 1, 5);
  const AugmentDraw d = DrawAugment(off, a);
  EXPECT_FALSE(d.look);
  AugmentOptions jitter_only;
  jitter_only.color_jitter_prob = 0.9;
  (void)DrawAugment(jitter_only, b);
  (void)DrawAugment(on, c);
  const uint64_t next_a = a(), next_b = b(), next_c = c();
  EXPECT_EQ(next_a, next_b);
  EXPECT_NE(next_a, next_c);
  // On: rates and ranges over many draws.
  on.grayscale_prob = 0.2;
  on.channel_shuffle_prob = 0.5;
  on.gamma = 0.3;
  on.blur_prob = 0.3;
  on.blur_sigma_max = 1.0;
  on.noise_prob = 0.4;
  on.noise_std_max = 0.03;
  int grey = 0, shuffled = 0, blurred = 0, noisy = 0;
  for (int i = 0; i < 2000; ++i) {
    auto rng = SampleRng(1, 0, i);
    const AugmentDraw x = DrawAugment(on, rng);
    EXPECT_TRUE(x.look);
    grey += x.grayscale;
    shuffled += x.channels != std::array<int, 3>{0, 1, 2};
    blurred += x.blur_sigma > 0;
    noisy += x.noise_std > 0;
    EXPECT_GE(x.gamma, 0.7);
    EXPECT_LE(x.gamma, 1.3);
    if (x.blur_sigma > 0) {
      EXPECT_GE(x.blur_sigma, 0.3);
      EXPECT_LE(x.blur_sigma, 1.0);
    }
    EXPECT_LE(x.noise_std, 0.03);
  }
  EXPECT_NEAR(grey / 2000.0, 0.2, 0.03);
  EXPECT_NEAR(shuffled / 2000.0, 0.5 * 5.0 / 6.0, 0.04);  // one permutation in six is the identity
  EXPECT_NEAR(blurred / 2000.0, 0.3, 0.03);
  EXPECT_NEAR(noisy / 2000.0, 0.4, 0.03);
}

TEST(AugmentTest, CameraLookAdjustmentsMatchTheirDefinitions) {
  const cv::Mat img(6, 6, CV_32FC3, cv::Scalar(0.2, 0.4, 0.6));  // RGB
  AugmentDraw d;
  d.look = true;
  d.gamma = 2.0;
  cv::Mat g = img.clone();
  ApplyCameraLook(d, 0, g);
  EXPECT_NEAR(g.at<cv::Vec3f>(2, 2)[0], 0.04, 1e-6);
  EXPECT_NEAR(g.at<cv::Vec3f>(2, 2)[2], 0.36, 1e-6);
  d.gamma = 1;
  d.channels = {2, 0, 1};
  cv::Mat p = img.clone();
  ApplyCameraLook(d, 0, p);
  EXPECT_NEAR(p.at<cv::Vec3f>(0, 0)[0], 0.6, 1e-6);
  EXPECT_NEAR(p.at<cv::Vec3f>(0, 0)[1], 0.2, 1e-6);
  EXPECT_NEAR(p.at<cv::Vec3f>(0, 0)[2], 0.4, 1e-6);
  d.channels = {0, 1, 2};
  d.grayscale = true;
  cv::Mat y = img.clone();
  ApplyCameraLook(d, 0, y);
  const float luma = 0.299f * 0.2f + 0.587f * 0.4f + 0.114f * 0.6f;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(y.at<cv::Vec3f>(3, 3)[c], luma, 1e-5);
  // Noise: fresh per frame, of the drawn σ, and the same again for the same frame.
  d.grayscale = false;
  d.noise_std = 0.02;
  d.noise_seed = 99;
  cv::Mat big(64, 64, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5)), n0 = big.clone(), n0b = big.clone(), n1 = big.clone();
  ApplyCameraLook(d, 0, n0);
  ApplyCameraLook(d, 0, n0b);
  ApplyCameraLook(d, 1, n1);
  EXPECT_EQ(cv::norm(n0, n0b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(n0, n1, cv::NORM_INF), 0.0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(n0.reshape(1), mean, stddev);
  EXPECT_NEAR(stddev[0], 0.02, 0.002);
  EXPECT_NEAR(mean[0], 0.5, 0.002);
  // Nothing happens without `look`.
  d.look = false;
  cv::Mat same = img.clone();
  ApplyCameraLook(d, 0, same);
  EXPECT_EQ(cv::norm(same, img, cv::NORM_INF), 0.0);
}

// Frames with a left-to-right ramp in blue (so a flip is visible) and red 40 + 5 i (which frame).
SampleList RampSamples(const testing::TempDir& dir, int n) {
  SampleList list;
  for (int i = 0; i < n; ++i) {
    cv::Mat img(64, 128, CV_8UC3);
    for (int x = 0; x < 128; ++x) img.col(x).setTo(cv::Scalar(x * 2, x * 2, 40 + i * 5));
    cv::imwrite(dir / ("f" + std::to_string(i) + ".png"), img);
  }
  for (int i = 1; i + 1 < n; ++i) {
    SampleRef r;
    r.frames = {dir / ("f" + std::to_string(i) + ".png"), dir / ("f" + std::to_string(i - 1) + ".png"),
                dir / ("f" + std::to_string(i + 1) + ".png")};
    r.intrinsics = {0.58, 1.92, 0.4, 0.5};
    r.label = "f" + std::to_string(i);
    list.samples.push_back(r);
  }
  return list;
}

TEST(MonoDatasetTest, TensorsPyramidFlipAndIntrinsics) {
  testing::TempDir dir;
  DatasetOptions o;
  o.width = 64;
  o.height = 32;
  o.augment_options.flip_prob = 1.0;  // always flip
  o.augment_options.color_jitter_prob = 0.0;
  MonoDataset ds(RampSamples(dir, 4), o);
  auto s = ds.Get(0, 0);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->frames.sizes(), (std::vector<int64_t>{3, 3, 32, 64}));
  ASSERT_EQ(s->target_pyramid.size(), 4u);
  EXPECT_EQ(s->target_pyramid[3].sizes(), (std::vector<int64_t>{3, 4, 8}));
  // Flipped: the ramp now falls from left to right.
  EXPECT_GT(s->frames[0][2][0][0].item<float>(), s->frames[0][2][0][63].item<float>() + 0.5);
  // cx' = 1 − 0.4 = 0.6 of the width.
  EXPECT_NEAR(s->K[0][2].item<float>(), 0.6 * 64, 1e-4);
  EXPECT_NEAR(s->K[1][1].item<float>(), 1.92 * 32, 1e-4);
  // No jitter: the networks' input equals the loss's frames.
  EXPECT_TRUE(torch::equal(s->frames, s->frames_aug));
  // Red (RGB channel 0) tells the frame: target 1, sources 0 and 2.
  EXPECT_NEAR(s->frames[0][0].mean().item<float>() * 255, 45, 0.6);
  EXPECT_NEAR(s->frames[1][0].mean().item<float>() * 255, 40, 0.6);
  EXPECT_NEAR(s->frames[2][0].mean().item<float>() * 255, 50, 0.6);
}

// The frame cache changes nothing but the work: the same tensors with and without it, also
// when every sample is flipped (the flip must not write into the cached image), and within
// its byte budget.
TEST(MonoDatasetTest, FrameCacheGivesTheSameSamplesWithinItsBudget) {
  testing::TempDir dir;
  DatasetOptions o;
  o.width = 64;
  o.height = 32;
  o.augment_options.flip_prob = 1.0;
  auto list = RampSamples(dir, 6);
  DatasetOptions uncached = o;
  uncached.frame_cache_bytes = 0;
  MonoDataset plain(list, uncached), cached(list, o);
  for (int epoch = 0; epoch < 2; ++epoch) {
    for (size_t i = 0; i < plain.size(); ++i) {
      auto a = plain.Get(i, epoch), b = cached.Get(i, epoch);
      ASSERT_TRUE(a.ok() && b.ok());
      EXPECT_TRUE(torch::equal(a->frames, b->frames)) << "epoch " << epoch << " sample " << i;
      EXPECT_TRUE(torch::equal(a->frames_aug, b->frames_aug));
      for (size_t s = 0; s < a->target_pyramid.size(); ++s) EXPECT_TRUE(torch::equal(a->target_pyramid[s], b->target_pyramid[s]));
    }
  }
  // 4 samples x 3 frames x 2 epochs = 24 reads of 6 distinct frames.
  EXPECT_EQ(cached.frame_cache().misses(), 6u);
  EXPECT_EQ(cached.frame_cache().hits(), 18u);
  EXPECT_EQ(cached.frame_cache().bytes(), 6u * 64 * 32 * 3);
  EXPECT_EQ(plain.frame_cache().bytes(), 0u);
  EXPECT_EQ(plain.frame_cache().hits(), 0u);

  DatasetOptions small = o;
  small.frame_cache_bytes = 2 * 64 * 32 * 3;  // room for two frames
  MonoDataset limited(list, small);
  for (size_t i = 0; i < limited.size(); ++i) ASSERT_TRUE(limited.Get(i, 0).ok());
  EXPECT_EQ(limited.frame_cache().bytes(), 2u * 64 * 32 * 3);
}

TEST(MonoDatasetTest, UnreadableFrameIsAnError) {
  testing::TempDir dir;
  auto list = RampSamples(dir, 3);
  ASSERT_TRUE(WriteFileAtomic(dir / "f2.png", "not a png").ok());
  MonoDataset ds(list, {});
  auto s = ds.Get(0, 0);
  EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument) << s.status();
}

TEST(DataLoaderTest, OrderIsAPermutationAndAResumeGivesTheSameBatches) {
  testing::TempDir dir;
  DatasetOptions o;
  o.width = 64;
  o.height = 32;
  auto ds = std::make_shared<MonoDataset>(RampSamples(dir, 12), o);  // 10 samples
  LoaderOptions lo;
  lo.batch_size = 3;
  lo.num_workers = 2;
  lo.prefetch_batches = 2;
  DataLoader loader(ds, lo);
  EXPECT_EQ(loader.batches_per_epoch(), 3);  // drop_last
  auto order = loader.EpochOrder(1);
  auto sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 10; ++i) EXPECT_EQ(sorted[i], i);
  EXPECT_NE(loader.EpochOrder(1), loader.EpochOrder(2));

  std::vector<torch::Tensor> full;
  loader.StartEpoch(1);
  while (auto b = loader.Next()) {
    ASSERT_TRUE(b->ok()) << b->status();
    full.push_back(b->value().frames_aug);
  }
  ASSERT_EQ(full.size(), 3u);
  loader.StartEpoch(1, /*first_batch=*/1);
  auto again = loader.Next();
  ASSERT_TRUE(again && again->ok());
  EXPECT_TRUE(torch::equal(again->value().frames_aug, full[1]));
  EXPECT_EQ(again->value().K.sizes(), (std::vector<int64_t>{3, 4, 4}));
  EXPECT_TRUE(torch::allclose(torch::matmul(again->value().K, again->value().inv_K), torch::eye(4).expand({3, 4, 4}), 1e-5, 1e-5));
}

}  // namespace
}  // namespace scat::train
