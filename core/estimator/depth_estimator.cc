#include "core/estimator/depth_estimator.h"

#include <torch/torch.h>

#include <opencv2/imgproc.hpp>

#include "core/model/disp_to_depth.h"

namespace scat {

int RoundToNetworkSide(int v) { return std::max(64, (v + 16) / 32 * 32); }

DepthEstimator::DepthEstimator(std::shared_ptr<const DepthModel> model, DepthEstimatorOptions options)
    : model_(std::move(model)), options_(std::move(options)) {
  width_ = options_.input_width > 0 ? RoundToNetworkSide(options_.input_width) : model_->input_width();
  height_ = options_.input_height > 0 ? RoundToNetworkSide(options_.input_height) : model_->input_height();
}

StatusOr<std::unique_ptr<DepthEstimator>> DepthEstimator::Create(const std::string& checkpoint_path,
                                                                 const DepthEstimatorOptions& options) {
  ASSIGN_OR_RETURN(torch::Device device, ParseDevice(options.device));
  ASSIGN_OR_RETURN(ModelBundle bundle, LoadModel(checkpoint_path, device));
  TorchDepthModelOptions mo;
  mo.fast_path = options.fast_path && device.is_cpu();
  std::shared_ptr<const DepthModel> model = MakeTorchDepthModel(std::move(bundle), device, mo);
  return Create(std::move(model), options);
}

StatusOr<std::unique_ptr<DepthEstimator>> DepthEstimator::Create(std::shared_ptr<const DepthModel> model,
                                                                 const DepthEstimatorOptions& options) {
  if (!model) return InvalidArgumentError("DepthEstimator needs a model");
  if (options.max_batch < 1) return InvalidArgumentError("max_batch must be at least 1");
  return std::unique_ptr<DepthEstimator>(new DepthEstimator(std::move(model), options));
}

StatusOr<torch::Tensor> DepthEstimator::Preprocess(const std::vector<cv::Mat>& images, PixelOrder order) const {
  const int H = height_, W = width_;
  auto batch = torch::empty({static_cast<int64_t>(images.size()), H, W, 3}, torch::kUInt8);
  for (size_t i = 0; i < images.size(); ++i) {
    const cv::Mat& img = images[i];
    if (img.empty()) return InvalidArgumentError("image " + std::to_string(i) + " is empty");
    if (img.type() != CV_8UC3)
      return InvalidArgumentError("image " + std::to_string(i) + " must be 8-bit with 3 channels, got type " +
                                  std::to_string(img.type()));
    cv::Mat dst(H, W, CV_8UC3, batch[i].data_ptr<uint8_t>());
    const bool shrink = img.cols * img.rows > W * H;
    try {
      cv::Mat resized = img;  // a frame already at the network size goes straight to the batch
      if (img.cols != W || img.rows != H)
        cv::resize(img, resized, cv::Size(W, H), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_CUBIC);
      if (order == PixelOrder::kBgr) cv::cvtColor(resized, dst, cv::COLOR_BGR2RGB);
      else resized.copyTo(dst);
    } catch (const cv::Exception& e) {
      return InvalidArgumentError(std::string("cannot resize image: ") + e.what());
    }
  }
  return batch.permute({0, 3, 1, 2}).to(model_->device()).to(torch::kFloat32).div_(255.0);
}

DepthResult DepthEstimator::Postprocess(const torch::Tensor& disp, int width, int height) const {
  namespace F = torch::nn::functional;
  c10::InferenceMode guard;
  const Architecture& a = metadata().architecture;
  // At the network size the bilinear resize is the identity (to the bit): skipped.
  auto up = disp.size(-1) == width && disp.size(-2) == height
                ? disp.reshape({height, width}).to(torch::kCPU).contiguous()
                : F::interpolate(disp.unsqueeze(0), F::InterpolateFuncOptions()
                                                        .size(std::vector<int64_t>{height, width})
                                                        .mode(torch::kBilinear)
                                                        .align_corners(false))
                      .squeeze(0).squeeze(0).to(torch::kCPU).contiguous();
  auto depth = (DispToDepth(up, a.min_depth, a.max_depth).depth * metadata().depth_scale).contiguous();
  DepthResult r;
  r.disparity = cv::Mat(height, width, CV_32FC1, up.data_ptr<float>()).clone();
  r.depth = cv::Mat(height, width, CV_32FC1, depth.data_ptr<float>()).clone();
  return r;
}

StatusOr<std::vector<DepthResult>> DepthEstimator::EstimateBatch(const std::vector<cv::Mat>& images,
                                                                 PixelOrder order) const {
  std::vector<DepthResult> out;
  out.reserve(images.size());
  for (size_t start = 0; start < images.size(); start += options_.max_batch) {
    size_t end = std::min(images.size(), start + static_cast<size_t>(options_.max_batch));
    std::vector<cv::Mat> chunk(images.begin() + start, images.begin() + end);
    ASSIGN_OR_RETURN(torch::Tensor input, Preprocess(chunk, order));
    ASSIGN_OR_RETURN(torch::Tensor disp, model_->Predict(input));
    c10::InferenceMode guard;
    for (size_t i = 0; i < chunk.size(); ++i) out.push_back(Postprocess(disp[i], chunk[i].cols, chunk[i].rows));
  }
  return out;
}

StatusOr<DepthResult> DepthEstimator::Estimate(const cv::Mat& image, PixelOrder order) const {
  ASSIGN_OR_RETURN(std::vector<DepthResult> r, EstimateBatch({image}, order));
  return std::move(r[0]);
}

}  // namespace scat
