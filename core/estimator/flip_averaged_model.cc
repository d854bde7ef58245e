#include "core/estimator/flip_averaged_model.h"

#include <torch/torch.h>

namespace scat {
namespace {

class FlipAveragedModel : public DepthModel {
 public:
  explicit FlipAveragedModel(std::shared_ptr<const DepthModel> inner) : inner_(std::move(inner)) {}

  StatusOr<torch::Tensor> Predict(const torch::Tensor& images) const override {
    torch::Tensor both;
    try {
      both = torch::cat({images, images.flip({3})}, 0);
    } catch (const std::exception& e) {
      return InternalError(std::string("flip averaging: ") + e.what());
    }
    ASSIGN_OR_RETURN(torch::Tensor d, inner_->Predict(both));
    try {
      const int64_t b = images.size(0);
      return BlendFlippedDisparities(d.slice(0, 0, b), d.slice(0, b).flip({3}));
    } catch (const std::exception& e) {
      return InternalError(std::string("flip averaging: ") + e.what());
    }
  }
  const CheckpointMetadata& metadata() const override { return inner_->metadata(); }
  torch::Device device() const override { return inner_->device(); }
  Precision precision() const override { return inner_->precision(); }

 private:
  std::shared_ptr<const DepthModel> inner_;
};

}  // namespace

torch::Tensor BlendFlippedDisparities(const torch::Tensor& l, const torch::Tensor& r) {
  const int64_t w = l.size(3);
  const auto u = torch::linspace(0.0, 1.0, w, l.options()).view({1, 1, 1, w});
  const auto left_mask = 1.0 - torch::clamp(20.0 * (u - 0.05), 0.0, 1.0);
  const auto right_mask = left_mask.flip({3});
  return right_mask * l + left_mask * r + (1.0 - left_mask - right_mask) * 0.5 * (l + r);
}

std::unique_ptr<DepthModel> MakeFlipAveragedModel(std::shared_ptr<const DepthModel> inner) {
  return std::make_unique<FlipAveragedModel>(std::move(inner));
}

}  // namespace scat
