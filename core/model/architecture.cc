#include "core/model/architecture.h"

#include <cmath>

namespace scat {

const char* KappaFormName(KappaForm f) { return f == KappaForm::kConstant ? "constant" : "per_level"; }

StatusOr<KappaForm> ParseKappaForm(const std::string& s) {
  if (s == "constant") return KappaForm::kConstant;
  if (s == "per_level" || s == "per-level") return KappaForm::kPerLevel;
  return InvalidArgumentError("unknown kappa form '" + s + "' (expected constant or per_level)");
}

Status Architecture::Validate() const {
  if (num_layers != 18 && num_layers != 34 && num_layers != 50)
    return InvalidArgumentError("num_layers must be 18, 34 or 50, got " + std::to_string(num_layers));
  if (!(kappa > 0.0 && kappa <= 1.0) || !std::isfinite(kappa))
    return InvalidArgumentError("kappa must be in (0, 1], got " + std::to_string(kappa));
  // The encoder halves the input five times and the decoder reflection-pads every level, so
  // each side needs at least 2 pixels at 1/32 scale.
  if (height < 64 || width < 64 || height % 32 != 0 || width % 32 != 0)
    return InvalidArgumentError("input size must be multiples of 32 and at least 64x64, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  if (!(min_depth > 0.0) || !(max_depth > min_depth))
    return InvalidArgumentError("need 0 < min_depth < max_depth, got " + std::to_string(min_depth) + ", " +
                                std::to_string(max_depth));
  return Status::Ok();
}

int Architecture::EncoderChannels(int level) const {
  static const int kBase[5] = {64, 64, 128, 256, 512};
  int c = kBase[level];
  return (num_layers > 34 && level > 0) ? c * 4 : c;
}

double Architecture::SkipFactor(int stage) const {
  if (kappa_form == KappaForm::kConstant) return kappa;
  return std::pow(kappa, stage - 1);  // stage 4 takes the innermost skip (f3): κ^3
}

}  // namespace scat
