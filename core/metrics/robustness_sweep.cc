// One robustness sweep; see robustness_sweep.h.
#include "core/metrics/robustness_sweep.h"

#include <algorithm>
#include <cstdio>
#include <set>

#include "core/corrupt/corruption.h"
#include "core/util/text_list.h"

namespace scat::metrics {
namespace {

size_t TableRank(const std::string& name) {
  const auto& all = corrupt::ListCorruptions();
  return std::find_if(all.begin(), all.end(), [&](const auto& c) { return c.name == name; }) - all.begin();
}

}  // namespace

std::string SweepCase::Name() const { return corruption + " severity " + std::to_string(severity); }

StatusOr<SweepSpec> ResolveSweep(const std::vector<std::string>& corruptions, const std::vector<int>& severities) {
  SweepSpec spec;
  if (corruptions.empty() || (corruptions.size() == 1 && corruptions[0] == "all")) {
    for (const auto& c : corrupt::ListCorruptions()) spec.corruptions.push_back(c.name);
  } else {
    std::set<std::string> seen;
    for (const std::string& name : corruptions) {
      ASSIGN_OR_RETURN(corrupt::CorruptionInfo info, corrupt::FindCorruption(name));
      if (!seen.insert(info.name).second) return InvalidArgumentError("corruption '" + name + "' given twice");
      spec.corruptions.push_back(info.name);
    }
    std::stable_sort(spec.corruptions.begin(), spec.corruptions.end(),
                     [](const auto& a, const auto& b) { return TableRank(a) < TableRank(b); });
  }
  if (severities.empty()) {
    spec.severities = {1, 2, 3, 4, 5};
  } else {
    std::set<int> seen;
    for (int s : severities) {
      if (s < 1 || s > 5) return InvalidArgumentError("severity " + std::to_string(s) + " is outside 1-5");
      if (!seen.insert(s).second) return InvalidArgumentError("severity " + std::to_string(s) + " given twice");
      spec.severities.push_back(s);
    }
  }
  return spec;
}

StatusOr<std::vector<std::string>> ParseCorruptionList(std::string_view list) {
  if (list.empty() || list == "all") return ResolveSweep({}, {1}).value().corruptions;
  const std::vector<std::string> names = SplitCommaList(list);
  if (names.empty()) return InvalidArgumentError("no corruptions in '" + std::string(list) + "'");
  ASSIGN_OR_RETURN(SweepSpec spec, ResolveSweep(names, {1}));
  return spec.corruptions;
}

StatusOr<std::vector<int>> ParseSeverityList(std::string_view list) {
  if (list.empty() || list == "all") return std::vector<int>{1, 2, 3, 4, 5};
  std::vector<int> out;
  for (const std::string& item : SplitCommaList(list)) {
    int a = 0, b = 0;
    char tail = 0;
    if (std::sscanf(item.c_str(), "%d-%d%c", &a, &b, &tail) == 2) {
      if (a > b) return InvalidArgumentError("severity range '" + item + "' is backwards");
      if (a < 1 || b > 5) return InvalidArgumentError("severity range '" + item + "' is outside 1-5");
      for (int s = a; s <= b; ++s) out.push_back(s);
    } else if (std::sscanf(item.c_str(), "%d%c", &a, &tail) == 1) {
      out.push_back(a);
    } else {
      return InvalidArgumentError("cannot read severity '" + item + "' (use e.g. 1,3,5 or 1-5)");
    }
  }
  if (out.empty()) return InvalidArgumentError("no severities in '" + std::string(list) + "'");
  ASSIGN_OR_RETURN(SweepSpec spec, ResolveSweep({"all"}, out));
  return spec.severities;
}

std::vector<SweepCase> SweepCases(const SweepSpec& spec) {
  std::vector<SweepCase> cases;
  for (const auto& c : spec.corruptions)
    for (int s : spec.severities) cases.push_back({c, s});
  return cases;
}

StatusOr<RobustnessSummary> SummarizeSweep(const SeverityScore& clean, const SweepSpec& spec,
                                           const std::vector<SeverityScore>& scores, const DeeTable& reference) {
  const std::vector<SweepCase> cases = SweepCases(spec);
  if (scores.size() != cases.size())
    return InvalidArgumentError("sweep has " + std::to_string(cases.size()) + " cases but " +
                                std::to_string(scores.size()) + " scores");
  std::vector<CorruptionScores> per_corruption;
  for (size_t i = 0; i < cases.size(); ++i) {
    if (per_corruption.empty() || per_corruption.back().corruption != cases[i].corruption)
      per_corruption.push_back({cases[i].corruption, {}});
    per_corruption.back().severities.push_back(scores[i]);
  }
  return ComputeRobustness(clean, per_corruption, reference);
}

}  // namespace scat::metrics
