// Recording evaluation results in a checkpoint's metadata (`evaluation`, a free-form object
// owned by the evaluator; see core/checkpoint/metadata.h): evaluation[key] = value, then the
// whole checkpoint is rewritten atomically (temp file + fsync + rename), so a crash leaves
// the old file or the new one.
//
// Free functions; concurrent writers to one checkpoint keep one writer's result.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "core/util/status.h"
#include "trainer/eval/ground_truth.h"

namespace scat::eval {

// "<split file stem>_<gt>", e.g. "test_files_annotated" for splits/test_files.txt.
std::string EvaluationKey(const std::string& split_path, GtSource gt);

// Errors as ReadCheckpoint and WriteCheckpoint.
Status StoreEvaluation(const std::string& checkpoint_path, const std::string& key, const nlohmann::json& value);

}  // namespace scat::eval
