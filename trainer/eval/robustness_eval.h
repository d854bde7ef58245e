// Robustness evaluation on KITTI-C (REFERENCE §4): the depth evaluation repeated for each
// corruption and severity, then RoboDepth's DEE, CE, RR, mCE and mRR (core/metrics/robustness.h).
//
// The corrupted images come either from a KITTI-C folder laid out
// `<kittic>/<corruption>/<severity>/<original relative image path>` (what scat-corrupt and
// RoboDepth write), or are made on the fly from the raw frames as KITTI-C makes them:
// BGR -> RGB, Pillow-Lanczos resize to 640x192, corrupt::Corrupt(name, severity, seed 42).
// The clean score is the ordinary evaluation of the raw frames (the paper's "clean" column).
//
// Thread-safety: as EvaluateWith; results are plain values.
#pragma once

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <functional>
#include <vector>

#include "core/corrupt/corruption.h"
#include "core/metrics/robustness.h"
#include "trainer/eval/evaluator.h"

namespace scat::eval {

struct RobustnessOptions {
  // Corruption names (metrics::ParseCorruptionList reads the command line's text); resolved
  // by metrics::ResolveSweep, the rules every robustness sweep follows: evaluated and
  // reported in RoboDepth's Table 1 order, each once. Default: empty = all 18.
  std::vector<std::string> corruptions;
  // Severities (1-5, each once) averaged per corruption; empty = 1..5. Default: 1..5.
  std::vector<int> severities = {1, 2, 3, 4, 5};
  // A KITTI-C folder to read corrupted images from. Default: empty (corrupt on the fly).
  std::string kittic_dir;
  // On-the-fly corruption: the seed reset before every image (KITTI-C's). Default: 42.
  uint32_t seed = 42;
  // On-the-fly corruption: Lanczos resize before corrupting, as KITTI-C's preparation;
  // 0 x 0 keeps the raw size. Default: 640 x 192.
  int corrupt_width = 640;
  int corrupt_height = 192;
  // Frost textures for on-the-fly frost. Default: null (procedural, see corrupt::CorruptOptions).
  std::shared_ptr<const corrupt::FrostTextures> frost_textures;
  // The DEE table that defines CE = 100 %. Default: RoboDepth's MonoDepth2 R18.
  metrics::DeeTable reference = metrics::MonoDepth2DeeTable();
  // Called before each (corruption, severity) case. Default: none.
  std::function<void(const std::string&, int)> on_case;
};

// One (corruption, severity) evaluation.
struct CorruptionCase {
  std::string corruption;
  int severity = 0;
  metrics::DepthErrors errors;  // mean over images
};

struct RobustnessResult {
  metrics::DepthErrors clean;
  std::vector<CorruptionCase> cases;  // corruption-major, Table 1 order, severities as given
  metrics::RobustnessSummary summary;
  // Mean abs_rel over every case: the "KITTI-C AbsRel" of the SCAT paper's Table 1.
  double kittic_abs_rel = 0;

  // metrics::RobustnessToJson(summary) (what --ce-reference reads back) plus "kittic_abs_rel",
  // "clean" (ErrorsToJson) and "cases" [{corruption, severity, abs_rel, ..., a3}].
  nlohmann::json ToJson() const;
  // Three Markdown tables: the SCAT paper's Table 1 columns (mCE, mRR, KITTI-C abs_rel, clean
  // abs_rel and δ<1.25); per corruption in RoboDepth's Table 1 column order (Clean, then
  // brightness ... jpeg_compression) the rows CE %, RR %, DEE, abs_rel, δ<1.25; and the per
  // severity abs_rel / δ<1.25.
  std::string ToMarkdown(const std::string& name = "model") const;
};

// The reference DEE table of an earlier report: either RobustnessResult::ToJson() itself or
// an object holding it under "robustness" (scat-eval's --json file). Errors as DeeTableFromJson.
StatusOr<metrics::DeeTable> ReferenceFromReport(const nlohmann::json& report);

// Raw frames corrupted on the fly, as described above.
ImageFn CorruptedImages(const std::string& data_root, const std::string& corruption, int severity,
                        const RobustnessOptions& options);
// <kittic_dir>/<corruption>/<severity>/<folder>/image_0x/data/%010d.png; NOT_FOUND naming it.
ImageFn KittiCImages(const std::string& kittic_dir, const std::string& corruption, int severity);

// Evaluates every case with `predict`, through metrics::RunSweep and SummarizeSweep (the
// loop and summary the StressTest RPC and the live probe use). `clean` is the clean
// evaluation when the caller has it already; otherwise (null) it is computed here. Errors as EvaluateWith and ComputeRobustness
// (e.g. a corruption missing from the reference table) and ResolveSweep (an unknown or
// repeated corruption, a severity outside 1-5 or repeated); a case's error names the case.
StatusOr<RobustnessResult> EvaluateRobustness(const DisparityFn& predict, const std::string& data_root,
                                              const std::vector<kitti::SplitEntry>& entries,
                                              const EvaluationOptions& options,
                                              const RobustnessOptions& robustness,
                                              const EvaluationResult* clean = nullptr);

}  // namespace scat::eval
