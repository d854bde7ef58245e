// RoboDepth robustness metrics; see robustness.h.
#include "core/metrics/robustness.h"

#include <algorithm>
#include <cmath>

namespace scat::metrics {

const DeeTable& MonoDepth2DeeTable() {
  static const DeeTable kTable{0.119,
                               {{"brightness", 0.130}, {"dark", 0.280}, {"fog", 0.155},
                                {"frost", 0.277}, {"snow", 0.511}, {"contrast", 0.187},
                                {"defocus_blur", 0.244}, {"glass_blur", 0.242}, {"motion_blur", 0.216},
                                {"zoom_blur", 0.201}, {"elastic_transform", 0.129}, {"color_quant", 0.193},
                                {"gaussian_noise", 0.384}, {"impulse_noise", 0.389}, {"shot_noise", 0.340},
                                {"iso_noise", 0.388}, {"pixelate", 0.145}, {"jpeg_compression", 0.196}}};
  return kTable;
}

double Dee(double abs_rel, double a1) { return (abs_rel - a1 + 1) / 2; }

double Round3(double v) { return std::round(v * 1000.0) / 1000.0; }

StatusOr<RobustnessSummary> ComputeRobustnessFromDee(const DeeTable& model, const DeeTable& reference) {
  if (model.corruption.empty()) return InvalidArgumentError("no corruptions to summarise");
  if (model.clean >= 1) return InvalidArgumentError("clean DEE must be below 1 for RR");
  RobustnessSummary s;
  s.dee_clean = model.clean;
  for (const auto& [name, dee] : model.corruption) {
    auto it = reference.corruption.find(name);
    if (it == reference.corruption.end())
      return InvalidArgumentError("corruption '" + name + "' is not in the CE reference table");
    if (it->second <= 0) return InvalidArgumentError("reference DEE of '" + name + "' is not positive");
    CorruptionRobustness c;
    c.corruption = name;
    c.dee = dee;
    c.ce = dee / it->second;
    c.rr = (1 - dee) / (1 - model.clean);
    s.mce += c.ce;
    s.mrr += c.rr;
    s.corruptions.push_back(c);
  }
  // Table 1 order (the built-in table's), then any others by name.
  static const std::vector<std::string> kOrder = {
      "brightness", "dark", "fog", "frost", "snow", "contrast", "defocus_blur", "glass_blur", "motion_blur",
      "zoom_blur", "elastic_transform", "color_quant", "gaussian_noise", "impulse_noise", "shot_noise",
      "iso_noise", "pixelate", "jpeg_compression"};
  auto rank = [&](const std::string& n) {
    return size_t(std::find(kOrder.begin(), kOrder.end(), n) - kOrder.begin());
  };
  std::stable_sort(s.corruptions.begin(), s.corruptions.end(),
                   [&](const auto& a, const auto& b) { return rank(a.corruption) < rank(b.corruption); });
  s.mce = 100 * s.mce / s.corruptions.size();
  s.mrr = 100 * s.mrr / s.corruptions.size();
  return s;
}

StatusOr<RobustnessSummary> ComputeRobustness(const SeverityScore& clean,
                                              const std::vector<CorruptionScores>& corruptions,
                                              const DeeTable& reference) {
  if (corruptions.empty()) return InvalidArgumentError("no corruptions to summarise");
  DeeTable model;
  model.clean = Dee(Round3(clean.abs_rel), Round3(clean.a1));
  std::vector<CorruptionRobustness> means;
  for (const auto& c : corruptions) {
    if (c.severities.empty()) return InvalidArgumentError("corruption '" + c.corruption + "' has no severities");
    if (model.corruption.count(c.corruption))
      return InvalidArgumentError("corruption '" + c.corruption + "' given twice");
    CorruptionRobustness m;
    m.corruption = c.corruption;
    for (const auto& s : c.severities) {
      m.abs_rel += s.abs_rel;
      m.a1 += s.a1;
    }
    m.abs_rel = Round3(m.abs_rel / c.severities.size());
    m.a1 = Round3(m.a1 / c.severities.size());
    model.corruption[c.corruption] = Dee(m.abs_rel, m.a1);
    means.push_back(m);
  }
  ASSIGN_OR_RETURN(RobustnessSummary s, ComputeRobustnessFromDee(model, reference));
  // Keep the caller's order and the severity means.
  std::vector<CorruptionRobustness> ordered;
  for (const auto& m : means)
    for (const auto& c : s.corruptions)
      if (c.corruption == m.corruption) {
        CorruptionRobustness o = c;
        o.abs_rel = m.abs_rel;
        o.a1 = m.a1;
        ordered.push_back(o);
      }
  s.corruptions = std::move(ordered);
  return s;
}

nlohmann::json RobustnessToJson(const RobustnessSummary& s) {
  nlohmann::json j;
  j["dee_clean"] = s.dee_clean;
  j["mce"] = s.mce;
  j["mrr"] = s.mrr;
  j["corruptions"] = nlohmann::json::array();
  for (const auto& c : s.corruptions)
    j["corruptions"].push_back({{"corruption", c.corruption}, {"abs_rel", c.abs_rel}, {"a1", c.a1},
                                {"dee", c.dee}, {"ce", c.ce}, {"rr", c.rr}});
  return j;
}

StatusOr<DeeTable> DeeTableFromJson(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("dee_clean") || !j["dee_clean"].is_number() || !j.contains("corruptions") ||
      !j["corruptions"].is_array())
    return InvalidArgumentError("CE reference needs 'dee_clean' (number) and 'corruptions' (array)");
  DeeTable t;
  t.clean = j["dee_clean"].get<double>();
  for (const auto& c : j["corruptions"]) {
    if (!c.is_object() || !c.contains("corruption") || !c["corruption"].is_string() || !c.contains("dee") ||
        !c["dee"].is_number())
      return InvalidArgumentError("each CE reference entry needs 'corruption' (string) and 'dee' (number)");
    t.corruption[c["corruption"].get<std::string>()] = c["dee"].get<double>();
  }
  if (t.corruption.empty()) return InvalidArgumentError("CE reference has no corruptions");
  return t;
}

}  // namespace scat::metrics
