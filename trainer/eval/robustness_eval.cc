// KITTI-C robustness evaluation; see robustness_eval.h.
#include "trainer/eval/robustness_eval.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <map>

#include "core/io/image.h"
#include "core/kitti/layout.h"
#include "core/metrics/robustness_sweep.h"

namespace scat::eval {
namespace {

std::string Fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Table 1's short column names.
std::string ShortName(const std::string& corruption) {
  static const std::map<std::string, std::string> kShort = {
      {"brightness", "Bright"},   {"dark", "Dark"},           {"fog", "Fog"},
      {"frost", "Frost"},         {"snow", "Snow"},           {"contrast", "Contrast"},
      {"defocus_blur", "Defocus"}, {"glass_blur", "Glass"},   {"motion_blur", "Motion"},
      {"zoom_blur", "Zoom"},      {"elastic_transform", "Elastic"}, {"color_quant", "Quant"},
      {"gaussian_noise", "Gaussian"}, {"impulse_noise", "Impulse"}, {"shot_noise", "Shot"},
      {"iso_noise", "ISO"},       {"pixelate", "Pixelate"},   {"jpeg_compression", "JPEG"}};
  auto it = kShort.find(corruption);
  return it == kShort.end() ? corruption : it->second;
}

}  // namespace

StatusOr<metrics::DeeTable> ReferenceFromReport(const nlohmann::json& report) {
  if (report.is_object() && report.contains("robustness")) return metrics::DeeTableFromJson(report["robustness"]);
  return metrics::DeeTableFromJson(report);
}

ImageFn CorruptedImages(const std::string& data_root, const std::string& corruption, int severity,
                        const RobustnessOptions& o) {
  corrupt::CorruptOptions co;
  co.seed = o.seed;
  co.frost_textures = o.frost_textures;
  const int w = o.corrupt_width, h = o.corrupt_height;
  ImageFn raw = RawImages(data_root);
  return [raw, corruption, severity, co, w, h](const kitti::SplitEntry& e) -> StatusOr<cv::Mat> {
    ASSIGN_OR_RETURN(cv::Mat bgr, raw(e));
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    if (w > 0 && h > 0 && (rgb.cols != w || rgb.rows != h)) {
      ASSIGN_OR_RETURN(rgb, corrupt::ResizeLanczos(rgb, w, h));
    }
    auto out = corrupt::Corrupt(rgb, corruption, severity, co);
    if (!out.ok()) return out.status().WithContext(corruption + " " + std::to_string(severity) + " of " + EntryName(e));
    cv::cvtColor(*out, bgr, cv::COLOR_RGB2BGR);
    return bgr;
  };
}

ImageFn KittiCImages(const std::string& kittic_dir, const std::string& corruption, int severity) {
  const std::string root = kittic_dir + "/" + corruption + "/" + std::to_string(severity);
  return [root](const kitti::SplitEntry& e) -> StatusOr<cv::Mat> {
    const std::string path = kitti::ImagePath(root, e.folder, e.frame, e.side);
    auto img = ReadImage(path);
    if (!img.ok() && img.status().code() == StatusCode::kNotFound)
      return NotFoundError("KITTI-C image not found: " + path);
    return img;
  };
}

StatusOr<RobustnessResult> EvaluateRobustness(const DisparityFn& predict, const std::string& data_root,
                                              const std::vector<kitti::SplitEntry>& entries,
                                              const EvaluationOptions& options, const RobustnessOptions& r,
                                              const EvaluationResult* clean) {
  ASSIGN_OR_RETURN(metrics::SweepSpec spec, metrics::ResolveSweep(r.corruptions, r.severities));
  // Fail on a corruption the CE table lacks before spending minutes evaluating it.
  for (const std::string& n : spec.corruptions)
    if (!r.reference.corruption.count(n))
      return InvalidArgumentError("corruption '" + n + "' is not in the CE reference table");

  RobustnessResult out;
  if (clean) {
    out.clean = clean->mean;
  } else {
    ASSIGN_OR_RETURN(EvaluationResult c, EvaluateWith(predict, RawImages(data_root), data_root, entries, options));
    out.clean = c.mean;
  }
  const std::vector<metrics::SweepCase> cases = metrics::SweepCases(spec);
  std::function<Status(size_t)> start = [&](size_t i) {
    if (r.on_case) r.on_case(cases[i].corruption, cases[i].severity);
    return Status::Ok();
  };
  std::function<StatusOr<metrics::DepthErrors>(size_t)> finish = [&](size_t i) -> StatusOr<metrics::DepthErrors> {
    const metrics::SweepCase& c = cases[i];
    ImageFn images = r.kittic_dir.empty() ? CorruptedImages(data_root, c.corruption, c.severity, r)
                                          : KittiCImages(r.kittic_dir, c.corruption, c.severity);
    ASSIGN_OR_RETURN(EvaluationResult res, EvaluateWith(predict, images, data_root, entries, options));
    return res.mean;
  };
  ASSIGN_OR_RETURN(std::vector<metrics::DepthErrors> errors, metrics::RunSweep(cases, 1, start, finish));
  std::vector<metrics::SeverityScore> scores;
  for (size_t i = 0; i < cases.size(); ++i) {
    out.cases.push_back({cases[i].corruption, cases[i].severity, errors[i]});
    out.kittic_abs_rel += errors[i].abs_rel;
    scores.push_back({errors[i].abs_rel, errors[i].a1});
  }
  out.kittic_abs_rel /= double(out.cases.size());
  ASSIGN_OR_RETURN(out.summary, metrics::SummarizeSweep({out.clean.abs_rel, out.clean.a1}, spec, scores, r.reference));
  return out;
}

nlohmann::json RobustnessResult::ToJson() const {
  nlohmann::json j = metrics::RobustnessToJson(summary);
  j["kittic_abs_rel"] = kittic_abs_rel;
  j["clean"] = ErrorsToJson(clean);
  j["cases"] = nlohmann::json::array();
  for (const auto& c : cases) {
    nlohmann::json e = ErrorsToJson(c.errors);
    e["corruption"] = c.corruption;
    e["severity"] = c.severity;
    j["cases"].push_back(e);
  }
  return j;
}

std::string RobustnessResult::ToMarkdown(const std::string& name) const {
  std::string s;
  s += "| | mCE ↓ | mRR ↑ | KITTI-C abs_rel ↓ | clean abs_rel ↓ | clean δ<1.25 ↑ |\n|---|---|---|---|---|---|\n";
  s += "| " + name + " | " + Fixed(summary.mce, 2) + " | " + Fixed(summary.mrr, 2) + " | " +
       Fixed(kittic_abs_rel, 3) + " | " + Fixed(clean.abs_rel, 3) + " | " + Fixed(clean.a1, 3) + " |\n\n";

  s += "| " + name + " | Clean";
  std::string rule = "|---|---";
  for (const auto& c : summary.corruptions) {
    s += " | " + ShortName(c.corruption);
    rule += "|---";
  }
  s += " |\n" + rule + "|\n";
  auto row = [&](const std::string& label, const std::string& clean_cell, auto cell) {
    s += "| " + label + " | " + clean_cell;
    for (const auto& c : summary.corruptions) s += " | " + cell(c);
    s += " |\n";
  };
  using CR = metrics::CorruptionRobustness;
  row("CE (%)", "", [](const CR& c) { return Fixed(100 * c.ce, 2); });
  row("RR (%)", "", [](const CR& c) { return Fixed(100 * c.rr, 2); });
  row("DEE", Fixed(summary.dee_clean, 3), [](const CR& c) { return Fixed(c.dee, 3); });
  row("abs_rel", Fixed(clean.abs_rel, 3), [](const CR& c) { return Fixed(c.abs_rel, 3); });
  row("δ<1.25", Fixed(clean.a1, 3), [](const CR& c) { return Fixed(c.a1, 3); });

  std::vector<int> sevs;
  for (const auto& c : cases)
    if (std::find(sevs.begin(), sevs.end(), c.severity) == sevs.end()) sevs.push_back(c.severity);
  s += "\n| abs_rel / δ<1.25";
  rule = "|---";
  for (int v : sevs) {
    s += " | severity " + std::to_string(v);
    rule += "|---";
  }
  s += " |\n" + rule + "|\n";
  for (const auto& c : summary.corruptions) {
    s += "| " + c.corruption;
    for (int v : sevs) {
      std::string cell = "–";
      for (const auto& k : cases)
        if (k.corruption == c.corruption && k.severity == v)
          cell = Fixed(k.errors.abs_rel, 3) + " / " + Fixed(k.errors.a1, 3);
      s += " | " + cell;
    }
    s += " |\n";
  }
  return s;
}

}  // namespace scat::eval
