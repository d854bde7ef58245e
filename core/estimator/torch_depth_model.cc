#include <torch/torch.h>

#include "core/estimator/depth_model.h"
#include "core/model/inference_depth_net.h"

namespace scat {

namespace {
class TorchDepthModel : public DepthModel {
 public:
  TorchDepthModel(ModelBundle bundle, const torch::Device& device, const TorchDepthModelOptions& options)
      : bundle_(std::move(bundle)), device_(device) {
    if (options.fast_path) fast_ = std::make_unique<InferenceDepthNet>(bundle_.depth, false, options.precision);
  }

  StatusOr<torch::Tensor> Predict(const torch::Tensor& images) const override {
    try {
      c10::InferenceMode guard;
      if (fast_) return fast_->forward(images)[0];
      DepthNet net = bundle_.depth;  // eval mode: forward reads the module only
      return net->forward(images)[0];
    } catch (const std::exception& e) {
      return InternalError(std::string("depth network failed: ") + e.what());
    }
  }
  const CheckpointMetadata& metadata() const override { return bundle_.metadata; }
  torch::Device device() const override { return device_; }
  Precision precision() const override { return fast_ ? fast_->precision() : Precision::kFloat32; }

 private:
  ModelBundle bundle_;
  torch::Device device_;
  std::unique_ptr<InferenceDepthNet> fast_;
};
}  // namespace

std::unique_ptr<DepthModel> MakeTorchDepthModel(ModelBundle bundle, const torch::Device& device,
                                                const TorchDepthModelOptions& options) {
  return std::make_unique<TorchDepthModel>(std::move(bundle), device, options);
}

}  // namespace scat
