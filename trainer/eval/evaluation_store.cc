// Evaluation results into checkpoint metadata; see evaluation_store.h.
#include "trainer/eval/evaluation_store.h"

#include <filesystem>

#include "core/checkpoint/checkpoint.h"

namespace scat::eval {

std::string EvaluationKey(const std::string& split_path, GtSource gt) {
  return std::filesystem::path(split_path).stem().string() + "_" + GtSourceName(gt);
}

Status StoreEvaluation(const std::string& checkpoint_path, const std::string& key, const nlohmann::json& value) {
  ASSIGN_OR_RETURN(Checkpoint ckpt, ReadCheckpoint(checkpoint_path));
  if (!ckpt.metadata.evaluation.is_object()) ckpt.metadata.evaluation = nlohmann::json::object();
  ckpt.metadata.evaluation[key] = value;
  return WriteCheckpoint(checkpoint_path, ckpt);
}

}  // namespace scat::eval
