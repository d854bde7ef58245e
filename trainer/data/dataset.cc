#include "trainer/data/dataset.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include "core/corrupt/corruption.h"
#include "core/geometry/intrinsics.h"
#include "core/io/depth_png.h"
#include "core/io/image.h"

namespace scat::train {

MonoDataset::MonoDataset(SampleList samples, DatasetOptions options)
    : samples_(std::move(samples)), options_(options), cache_(std::make_shared<FrameCache>(options.frame_cache_bytes)) {}

namespace {

// CV_8UC3 or CV_32FC3 RGB (H, W) → float (3, H, W) in [0, 1].
torch::Tensor ToTensor(const cv::Mat& rgb) {
  cv::Mat f;
  if (rgb.depth() == CV_32F) {
    f = rgb.isContinuous() ? rgb : rgb.clone();
  } else {
    rgb.convertTo(f, CV_32F, 1.0 / 255.0);
  }
  return torch::from_blob(f.data, {f.rows, f.cols, 3}, torch::kFloat).permute({2, 0, 1}).clone();
}

}  // namespace

StatusOr<Sample> MonoDataset::Get(size_t index, int64_t epoch) const {
  if (index >= samples_.samples.size()) return OutOfRangeError("sample index out of range");
  const SampleRef& ref = samples_.samples[index];
  auto rng = SampleRng(options_.seed, epoch, static_cast<int64_t>(index));
  AugmentDraw draw;
  if (options_.augment) draw = DrawAugment(options_.augment_options, rng);
  // Drawn after the augmentation so that samples without corruption see the same draws.
  const InputCorruption& ic = options_.corruption;
  std::string corruption;
  int severity = 0;
  uint32_t corruption_seed = 0;
  if (!ic.names.empty() && !ic.severities.empty() && std::uniform_real_distribution<double>(0, 1)(rng) < ic.probability) {
    corruption = ic.names[std::uniform_int_distribution<size_t>(0, ic.names.size() - 1)(rng)];
    severity = ic.severities[std::uniform_int_distribution<size_t>(0, ic.severities.size() - 1)(rng)];
    corruption_seed = static_cast<uint32_t>(rng());
  }

  Sample out;
  std::vector<torch::Tensor> clean, aug;
  for (size_t f = 0; f < ref.frames.size(); ++f) {
    ASSIGN_OR_RETURN(cv::Mat resized, cache_->Get(ref.frames[f], options_.width, options_.height));
    if (draw.flip) {  // into a new image: the cache's must stay as it is
      cv::Mat flipped;
      cv::flip(resized, flipped, 1);
      resized = flipped;
    }
    if (f == 0) {
      cv::Mat level = resized;
      out.target_pyramid.push_back(ToTensor(level));
      for (int s = 1; s < options_.num_scales; ++s) {
        ASSIGN_OR_RETURN(level, corrupt::ResizeLanczos(level, options_.width >> s, options_.height >> s));
        out.target_pyramid.push_back(ToTensor(level));
      }
    }
    cv::Mat fl;
    resized.convertTo(fl, CV_32F, 1.0 / 255.0);
    clean.push_back(ToTensor(fl));
    if (draw.jitter) ApplyColorJitter(draw, fl);
    ApplyCameraLook(draw, static_cast<int>(f), fl);
    const bool altered = draw.jitter || draw.look;
    if (!corruption.empty()) {
      cv::Mat input8;
      fl.convertTo(input8, CV_8U, 255.0);
      corrupt::CorruptOptions co;
      co.seed = corruption_seed + static_cast<uint32_t>(f);
      ASSIGN_OR_RETURN(cv::Mat corrupted, corrupt::Corrupt(input8, corruption, severity, co));
      aug.push_back(ToTensor(corrupted));
    } else if (altered) {
      aug.push_back(ToTensor(fl));
    } else {
      aug.push_back(clean.back());
    }
  }
  out.frames = torch::stack(clean);
  out.frames_aug = torch::stack(aug);
  NormalizedIntrinsics n = ref.intrinsics;
  if (draw.flip) n.cx = 1.0 - n.cx;
  out.K = IntrinsicsMatrix(n, options_.width, options_.height);
  if (ref.stereo_tx != 0) {
    out.stereo_T = torch::eye(4);
    out.stereo_T[0][3] = static_cast<float>(draw.flip ? -ref.stereo_tx : ref.stereo_tx);
  }
  if (options_.load_poses) {
    if (ref.source_transforms.size() + 1 != ref.frames.size()) {
      return FailedPreconditionError("sample '" + ref.label + "' has no exact poses (a poses.txt in its drive folder)");
    }
    auto T = torch::eye(4).repeat({static_cast<int64_t>(ref.source_transforms.size()), 1, 1});
    for (size_t i = 0; i < ref.source_transforms.size(); ++i) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) T[static_cast<int64_t>(i)][r][c] = static_cast<float>(ref.source_transforms[i][4 * r + c]);
      }
    }
    if (draw.flip) {
      auto M = torch::diag(torch::tensor({-1.f, 1.f, 1.f, 1.f}));
      T = torch::matmul(torch::matmul(M, T), M);
    }
    out.source_T = T;
  }
  if (options_.load_depth_gt) {
    if (ref.depth_gt.empty()) return FailedPreconditionError("sample '" + ref.label + "' has no depth ground truth path");
    ASSIGN_OR_RETURN(cv::Mat gt, ReadDepthPng(ref.depth_gt));
    cv::Mat resized;
    cv::resize(gt, resized, cv::Size(options_.width, options_.height), 0, 0, cv::INTER_NEAREST);
    if (draw.flip) cv::flip(resized, resized, 1);
    out.depth_gt = torch::from_blob(resized.data, {1, resized.rows, resized.cols}, torch::kFloat).clone();
  }
  return out;
}

StatusOr<Batch> Collate(const std::vector<Sample>& samples) {
  if (samples.empty()) return InvalidArgumentError("cannot collate an empty batch");
  Batch b;
  std::vector<torch::Tensor> frames, aug, K;
  for (const auto& s : samples) {
    frames.push_back(s.frames);
    aug.push_back(s.frames_aug);
    K.push_back(s.K);
  }
  b.frames = torch::stack(frames);
  b.frames_aug = torch::stack(aug);
  b.K = torch::stack(K);
  b.inv_K = torch::inverse(b.K);
  // An optional per-sample tensor: stacked when every sample has it, an error when only some do.
  auto stack_optional = [&samples](torch::Tensor Sample::*member, const char* what, torch::Tensor* out) -> Status {
    if (!(samples[0].*member).defined()) return Status::Ok();
    std::vector<torch::Tensor> all;
    for (const auto& x : samples) {
      if (!(x.*member).defined()) return InvalidArgumentError(std::string("some samples of the batch have ") + what + ", some not");
      all.push_back(x.*member);
    }
    *out = torch::stack(all);
    return Status::Ok();
  };
  RETURN_IF_ERROR(stack_optional(&Sample::stereo_T, "a stereo frame", &b.stereo_T));
  RETURN_IF_ERROR(stack_optional(&Sample::depth_gt, "depth ground truth", &b.depth_gt));
  RETURN_IF_ERROR(stack_optional(&Sample::source_T, "exact poses", &b.source_T));
  for (size_t s = 0; s < samples[0].target_pyramid.size(); ++s) {
    std::vector<torch::Tensor> level;
    for (const auto& x : samples) level.push_back(x.target_pyramid[s]);
    b.target_pyramid.push_back(torch::stack(level));
  }
  return b;
}

Batch Batch::To(const torch::Device& device) const {
  Batch b;
  b.frames = frames.to(device, /*non_blocking=*/true);
  b.frames_aug = frames_aug.to(device, true);
  b.K = K.to(device, true);
  b.inv_K = inv_K.to(device, true);
  if (depth_gt.defined()) b.depth_gt = depth_gt.to(device, true);
  if (stereo_T.defined()) b.stereo_T = stereo_T.to(device, true);
  if (source_T.defined()) b.source_T = source_T.to(device, true);
  if (aux) b.aux = std::make_shared<Batch>(aux->To(device));
  for (const auto& t : target_pyramid) b.target_pyramid.push_back(t.to(device, true));
  return b;
}

}  // namespace scat::train
