// The self-describing part of a .ckpt: a versioned JSON block with the architecture, how the
// model was trained, on what data, how it scored, and when/by what it was made.
//
// JSON shape (format_version 1):
//   { "format_version": 1, "project_version": "0.1.0", "created_at": "2026-12-16T16:00:00Z",
//     "architecture": { "num_layers": 18, "kappa": 0.7, "kappa_form": "constant",
//                       "height": 192, "width": 640, "min_depth": 0.1, "max_depth": 100.0 },
//     "has_pose": true,
//     "training": { "mode": "scat", "hyperparameters": {...} },
//     "data": {...}, "evaluation": {...},
//     "inference": { "depth_scale": 1.0 },
//     "weights_sha256": "<hex of the tensor payload>" }
// `training.hyperparameters`, `data` and `evaluation` are free-form objects owned by the
// trainer and the evaluator.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "core/model/architecture.h"
#include "core/util/status.h"

namespace scat {

inline constexpr int kCheckpointFormatVersion = 1;

struct CheckpointMetadata {
  // Default: the current format.
  int format_version = kCheckpointFormatVersion;
  // Default: this build's version.
  std::string project_version = SCAT_VERSION;
  // ISO 8601 UTC; filled by WriteCheckpoint when empty. Default: empty.
  std::string created_at;
  Architecture architecture;
  // Whether the file holds a PoseNet as well. Default: false.
  bool has_pose = false;
  // "baseline", "da", "ada", "scat", "imported", "init" ... Default: "init" (untrained).
  std::string training_mode = "init";
  nlohmann::json hyperparameters = nlohmann::json::object();
  nlohmann::json data = nlohmann::json::object();
  nlohmann::json evaluation = nlohmann::json::object();
  // Metres per unit of predicted depth (median-scaling factor learned on validation data, or
  // 5.4 for stereo-trained models). Default: 1.0 (relative depth).
  double depth_scale = 1.0;
  // SHA-256 of the tensor payload; filled by WriteCheckpoint. Default: empty.
  std::string weights_sha256;

  nlohmann::json ToJson() const;
  // INVALID_ARGUMENT for missing or ill-typed fields, UNIMPLEMENTED for a newer format.
  static StatusOr<CheckpointMetadata> FromJson(const nlohmann::json& j);
};

// "2026-12-16T16:27:40Z"
std::string UtcTimestamp();

}  // namespace scat
