// The architecture of a depth model: everything needed to rebuild the network from a
// checkpoint. Recorded in every .ckpt (see core/checkpoint/metadata.h).
#pragma once

#include <string>

#include "core/util/status.h"

namespace scat {

// How κ scales the decoder's long skip connections (SDN, REFERENCE §1).
enum class KappaForm {
  kConstant,  // every skip × κ (the SCAT paper's form)
  kPerLevel,  // skip from encoder level d × κ^d: innermost skip κ^(N-1), outermost κ^0 (ScaleLong)
};

const char* KappaFormName(KappaForm f);  // "constant" / "per_level"
StatusOr<KappaForm> ParseKappaForm(const std::string& s);

struct Architecture {
  // ResNet depth: 18, 34 or 50. Default: 18 (the Monodepth2 and SCAT reference).
  int num_layers = 18;
  // Skip scale κ; 1.0 is the plain U-Net. Default: 1.0 (SCAT trains with 0.7).
  double kappa = 1.0;
  // Default: constant.
  KappaForm kappa_form = KappaForm::kConstant;
  // Network input size: multiples of 32, at least 64. Default: 640x192 (KITTI reference).
  int height = 192;
  int width = 640;
  // disp_to_depth range in metres. Defaults: 0.1 and 100 (Monodepth2).
  double min_depth = 0.1;
  double max_depth = 100.0;

  // INVALID_ARGUMENT naming the first bad field.
  Status Validate() const;
  // Number of encoder channels at the deepest level (512 or 2048).
  int EncoderChannels(int level) const;
  // Factor applied to the skip that enters decoder stage i (1..4), i.e. encoder feature i-1.
  double SkipFactor(int stage) const;
};

}  // namespace scat
