// Import and export of reference Monodepth2 weights (torch.save files).
//
// Key mapping (REFERENCE §2), our checkpoint name  <-  Monodepth2 file key:
//   depth.encoder.<k>   <-  encoder.pth       <k> = encoder.conv1.weight, encoder.layer1.0.bn1.* ...
//   depth.decoder.<k>   <-  depth.pth         <k> = decoder.{0..13}.conv[.conv].{weight,bias}
//   pose.encoder.<k>    <-  pose_encoder.pth  (6-channel conv1)
//   pose.decoder.<k>    <-  pose.pth          <k> = net.{0..3}.{weight,bias}
// encoder.fc.* (the unused ImageNet classifier) is dropped on import and written as zeros on
// export, so Monodepth2's strict load_state_dict accepts our files.
#pragma once

#include <string>

#include "core/checkpoint/checkpoint.h"

namespace scat {

struct Monodepth2Files {
  std::string encoder;       // required
  std::string depth;         // required
  std::string pose_encoder;  // optional: both pose files or neither
  std::string pose;
};

// ResNet depth is inferred from the keys; input size from the encoder's height/width
// entries (640x192 when absent). The result's training_mode is "imported" and its data
// section names the source files.
StatusOr<Checkpoint> ImportMonodepth2(const Monodepth2Files& files);

// Writes encoder.pth, depth.pth (and pose_encoder.pth, pose.pth when the checkpoint has a
// pose network) into `dir`. κ ≠ 1 cannot be expressed in Monodepth2 and is refused.
Status ExportMonodepth2(const Checkpoint& ckpt, const std::string& dir);

}  // namespace scat
