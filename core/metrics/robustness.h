// RoboDepth's robustness metrics (REFERENCE section 4): per corruption the Depth Estimation
// Error DEE = (abs_rel - a1 + 1) / 2 of the severity-averaged (3-decimal) abs_rel and
// delta<1.25, the Corruption Error CE = DEE / DEE_ref and the Resilience Rate
// RR = (1 - DEE) / (1 - DEE_clean); mCE and mRR are their unweighted means, x100.
//
// CE is normalised by a reference model's DEE table: RoboDepth's MonoDepth2 R18 640x192 by
// default (the KITTI-C convention), or another model's (e.g. read from an earlier report).
//
// Thread-safety: pure functions; the built-in table is an immutable static.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/util/status.h"

namespace scat::metrics {

// abs_rel and delta < 1.25 of one evaluation (a corruption at one severity, or clean).
struct SeverityScore {
  double abs_rel = 0;
  double a1 = 0;
};

struct CorruptionScores {
  std::string corruption;               // e.g. "fog"
  std::vector<SeverityScore> severities;  // usually 5 (severities 1..5)
};

// A model's DEE table: clean and per corruption.
struct DeeTable {
  double clean = 0;
  std::map<std::string, double> corruption;
};

// RoboDepth's MonoDepth2 R18 (mono, 640x192) table, which defines CE = 100.
const DeeTable& MonoDepth2DeeTable();

// Reads {"dee_clean": x, "corruptions": [{"corruption": name, "dee": y}, ...]} (the JSON
// that RobustnessToJson writes). INVALID_ARGUMENT when fields are missing.
StatusOr<DeeTable> DeeTableFromJson(const nlohmann::json& report);

// (abs_rel - a1 + 1) / 2.
double Dee(double abs_rel, double a1);

// Rounds half away from zero to 3 decimals, as the published tables do.
double Round3(double v);

struct CorruptionRobustness {
  std::string corruption;
  double abs_rel = 0, a1 = 0;  // severity means, rounded to 3 decimals
  double dee = 0, ce = 0, rr = 0;  // ce and rr as fractions (x100 for the table)
};

struct RobustnessSummary {
  double dee_clean = 0;
  std::vector<CorruptionRobustness> corruptions;  // in the input's order
  double mce = 0;  // x100
  double mrr = 0;  // x100
};

// From per-severity scores. INVALID_ARGUMENT for no corruptions, a corruption without
// severities or missing from `reference`, or a non-positive reference DEE.
StatusOr<RobustnessSummary> ComputeRobustness(const SeverityScore& clean,
                                              const std::vector<CorruptionScores>& corruptions,
                                              const DeeTable& reference = MonoDepth2DeeTable());

// From DEE values directly (e.g. a published table). Same errors.
StatusOr<RobustnessSummary> ComputeRobustnessFromDee(const DeeTable& model,
                                                     const DeeTable& reference = MonoDepth2DeeTable());

nlohmann::json RobustnessToJson(const RobustnessSummary& s);

}  // namespace scat::metrics
