#include "trainer/adversarial/probe_noise.h"

#include <torch/torch.h>

#include <algorithm>

#include "core/metrics/depth_errors.h"
#include "core/util/text_list.h"

namespace scat::adversarial {
namespace {

torch::Tensor LowFrequency(const torch::Tensor& x, int64_t factor) {
  namespace F = torch::nn::functional;
  const int64_t h = std::max<int64_t>(1, x.size(2) / factor), w = std::max<int64_t>(1, x.size(3) / factor);
  const auto coarse = torch::randn({x.size(0), x.size(1), h, w}, x.options());
  return F::interpolate(coarse, F::InterpolateFuncOptions()
                                    .size(std::vector<int64_t>{x.size(2), x.size(3)})
                                    .mode(torch::kBilinear)
                                    .align_corners(false));
}

}  // namespace

const std::vector<std::string>& ProbeNoiseFamilies() {
  static const std::vector<std::string> kFamilies = {"white", "grey", "shift", "low8", "low32", "gradient"};
  return kFamilies;
}

StatusOr<std::vector<std::string>> ParseProbeNoise(const std::string& list) {
  std::vector<std::string> out = {"white"};
  bool white_named = false;
  for (const std::string& item : SplitCommaList(list)) {
    const auto& known = ProbeNoiseFamilies();
    if (std::find(known.begin(), known.end(), item) == known.end()) {
      return InvalidArgumentError("unknown probe noise '" + item + "' (white, grey, shift, low8, low32, gradient)");
    }
    if (item == "white") {
      if (white_named) return InvalidArgumentError("probe noise 'white' is named twice");
      white_named = true;
      continue;
    }
    if (std::find(out.begin(), out.end(), item) != out.end()) {
      return InvalidArgumentError("probe noise '" + item + "' is named twice");
    }
    out.push_back(item);
  }
  return out;
}

StatusOr<torch::Tensor> ProbeNoise(const std::string& family, const torch::Tensor& x, const torch::Tensor& gradient) {
  if (x.dim() != 4) return InvalidArgumentError("probe noise needs frames (N, C, H, W)");
  if (family == "white") return torch::randn_like(x);
  if (family == "grey") return torch::randn({x.size(0), 1, x.size(2), x.size(3)}, x.options()).expand_as(x).contiguous();
  if (family == "shift") return torch::randn({x.size(0), x.size(1), 1, 1}, x.options()).expand_as(x).contiguous();
  if (family == "low8") return LowFrequency(x, 8);
  if (family == "low32") return LowFrequency(x, 32);
  if (family == "gradient") {
    if (!gradient.defined() || gradient.sizes() != x.sizes()) {
      return InvalidArgumentError("probe noise 'gradient' needs the loss gradient with the frames' shape");
    }
    return gradient.detach().clone();
  }
  return InvalidArgumentError("unknown probe noise '" + family + "'");
}

StatusOr<double> BatchAbsRel(const torch::Tensor& disp, const torch::Tensor& gt) {
  if (disp.dim() != 4 || gt.dim() != 4 || disp.size(0) != gt.size(0) || disp.size(1) != 1 || gt.size(1) != 1) {
    return InvalidArgumentError("BatchAbsRel needs disparities (B, 1, h, w) and ground truth (B, 1, H, W)");
  }
  metrics::EigenEvalOptions options;
  options.eigen_crop = false;
  options.near_max_depth = 0;
  const auto d = disp.detach().to(torch::kCPU, torch::kFloat).contiguous();
  const auto g = gt.detach().to(torch::kCPU, torch::kFloat).contiguous();
  double sum = 0;
  for (int64_t b = 0; b < d.size(0); ++b) {
    auto db = d[b][0].contiguous();
    auto gb = g[b][0].contiguous();
    const cv::Mat dm(static_cast<int>(db.size(0)), static_cast<int>(db.size(1)), CV_32F, db.data_ptr<float>());
    const cv::Mat gm(static_cast<int>(gb.size(0)), static_cast<int>(gb.size(1)), CV_32F, gb.data_ptr<float>());
    ASSIGN_OR_RETURN(const metrics::DepthErrors e, metrics::EvaluateDisparity(gm, dm, options));
    sum += e.abs_rel;
  }
  return sum / static_cast<double>(d.size(0));
}

}  // namespace scat::adversarial
