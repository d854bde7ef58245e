#include "trainer/data/dataset.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include "core/corrupt/corruption.h"
#include "core/geometry/intrinsics.h"
#include "core/io/image.h"

namespace scat::train {

MonoDataset::MonoDataset(SampleList samples, DatasetOptions options)
    : samples_(std::move(samples)), options_(options) {}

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

  Sample out;
  std::vector<torch::Tensor> clean, aug;
  for (size_t f = 0; f < ref.frames.size(); ++f) {
    ASSIGN_OR_RETURN(cv::Mat bgr, ReadImage(ref.frames[f]));
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    ASSIGN_OR_RETURN(cv::Mat resized, corrupt::ResizeLanczos(rgb, options_.width, options_.height));
    if (draw.flip) cv::flip(resized, resized, 1);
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
    if (draw.jitter) {
      ApplyColorJitter(draw, fl);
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
  for (const auto& t : target_pyramid) b.target_pyramid.push_back(t.to(device, true));
  return b;
}

}  // namespace scat::train
