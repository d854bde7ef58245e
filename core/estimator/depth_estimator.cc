#include "core/estimator/depth_estimator.h"

#include <torch/torch.h>

#include <opencv2/imgproc.hpp>

#include "core/estimator/flip_averaged_model.h"
#include "core/model/disp_to_depth.h"

namespace scat {

int RoundToNetworkSide(int v) { return std::max(64, (v + 16) / 32 * 32); }

namespace {
// The Status for the exception being handled (call from inside a catch block only).
Status CurrentExceptionStatus(const std::string& stage) {
  try {
    throw;
  } catch (const std::bad_alloc&) {
    return InternalError(stage + " failed: out of memory");
  } catch (const c10::Error& e) {
    return InternalError(stage + " failed: " + e.what_without_backtrace());
  } catch (const std::exception& e) {
    return InternalError(stage + " failed: " + e.what());
  } catch (...) {
    return InternalError(stage + " failed with an unknown exception");
  }
}
}  // namespace

DepthEstimator::DepthEstimator(std::shared_ptr<const DepthModel> model, DepthEstimatorOptions options)
    : model_(std::move(model)), options_(std::move(options)) {
  width_ = options_.input_width > 0 ? RoundToNetworkSide(options_.input_width) : model_->input_width();
  height_ = options_.input_height > 0 ? RoundToNetworkSide(options_.input_height) : model_->input_height();
}

StatusOr<std::unique_ptr<DepthEstimator>> DepthEstimator::Create(const std::string& checkpoint_path,
                                                                 const DepthEstimatorOptions& options) {
  // The options are checked before the file is read.
  if (options.env == nullptr) return InvalidArgumentError("DepthEstimatorOptions.env must not be null");
  ASSIGN_OR_RETURN(torch::Device device, ParseDevice(options.device));
  ASSIGN_OR_RETURN(const Precision precision, ParsePrecision(options.precision));
  TorchDepthModelOptions mo;
  mo.fast_path = options.fast_path && device.is_cpu();
  if (precision == Precision::kBFloat16 && !mo.fast_path) {
    return InvalidArgumentError("precision bf16 runs on the CPU fast path only (fast_path on, device cpu)");
  }
  mo.precision = precision;
  ASSIGN_OR_RETURN(ModelBundle bundle, LoadModel(checkpoint_path, device, options.env));
  std::shared_ptr<const DepthModel> model = MakeTorchDepthModel(std::move(bundle), device, mo);
  return Create(std::move(model), options);
}

StatusOr<std::unique_ptr<DepthEstimator>> DepthEstimator::Create(std::shared_ptr<const DepthModel> model,
                                                                 const DepthEstimatorOptions& options) {
  if (!model) return InvalidArgumentError("DepthEstimator needs a model");
  if (options.max_batch < 1) return InvalidArgumentError("max_batch must be at least 1");
  if (options.flip_average) model = MakeFlipAveragedModel(std::move(model));
  return std::unique_ptr<DepthEstimator>(new DepthEstimator(std::move(model), options));
}

StatusOr<torch::Tensor> DepthEstimator::Preprocess(const std::vector<cv::Mat>& images, PixelOrder order) const {
  try {
    return PreprocessOrThrow(images, order);
  } catch (...) {
    return CurrentExceptionStatus("preprocessing");
  }
}

StatusOr<torch::Tensor> DepthEstimator::PreprocessOrThrow(const std::vector<cv::Mat>& images, PixelOrder order) const {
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

StatusOr<DepthResult> DepthEstimator::Postprocess(const torch::Tensor& disp, int width, int height) const {
  if (!disp.defined() || disp.dim() < 2 || disp.dim() > 3 || (disp.dim() == 3 && disp.size(0) != 1) ||
      disp.scalar_type() != torch::kFloat32)
    return InternalError("postprocessing failed: the model's disparity is not one float (1, h, w) map" +
                         (disp.defined() ? ", got shape " + c10::str(disp.sizes()) : std::string(", got none")));
  if (width < 1 || height < 1)
    return InternalError("postprocessing failed: output size " + std::to_string(width) + "x" + std::to_string(height));
  try {
    return PostprocessOrThrow(disp.dim() == 2 ? disp.unsqueeze(0) : disp, width, height);
  } catch (...) {
    return CurrentExceptionStatus("postprocessing");
  }
}

DepthResult DepthEstimator::PostprocessOrThrow(const torch::Tensor& disp, int width, int height) const {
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
    StatusOr<torch::Tensor> predicted = InternalError("prediction failed");
    try {
      predicted = model_->Predict(input);
    } catch (...) {
      predicted = CurrentExceptionStatus("prediction");
    }
    ASSIGN_OR_RETURN(torch::Tensor disp, std::move(predicted));
    if (!disp.defined() || disp.dim() < 1 || disp.size(0) != static_cast<int64_t>(chunk.size()))
      return InternalError("prediction failed: the model returned " +
                           (disp.defined() ? "shape " + c10::str(disp.sizes()) : std::string("nothing")) + " for " +
                           std::to_string(chunk.size()) + " images");
    c10::InferenceMode guard;
    for (size_t i = 0; i < chunk.size(); ++i) {
      ASSIGN_OR_RETURN(DepthResult r, Postprocess(disp[i], chunk[i].cols, chunk[i].rows));
      out.push_back(std::move(r));
    }
  }
  return out;
}

StatusOr<DepthResult> DepthEstimator::Estimate(const cv::Mat& image, PixelOrder order) const {
  ASSIGN_OR_RETURN(std::vector<DepthResult> r, EstimateBatch({image}, order));
  return std::move(r[0]);
}

}  // namespace scat
