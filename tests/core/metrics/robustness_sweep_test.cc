// core/metrics/robustness_sweep: the one set of rules every door (scat-eval, the StressTest
// RPC, the live probe) resolves its corruptions and severities with, the case loop's order
// and look-ahead, and the summary of its scores.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/metrics/robustness_sweep.h"

namespace scat::metrics {
namespace {

TEST(RobustnessSweepTest, ResolvesAllAndSortsIntoTableOneOrder) {
  auto all = ResolveSweep({}, {});
  ASSERT_TRUE(all.ok()) << all.status();
  ASSERT_EQ(all->corruptions.size(), 18u);
  EXPECT_EQ(all->corruptions.front(), "brightness");
  EXPECT_EQ(all->corruptions.back(), "jpeg_compression");
  EXPECT_EQ(all->severities, (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(ResolveSweep({"all"}, {3})->corruptions.size(), 18u);

  auto two = ResolveSweep({"jpeg_compression", "fog"}, {5, 1});
  ASSERT_TRUE(two.ok()) << two.status();
  EXPECT_EQ(two->corruptions, (std::vector<std::string>{"fog", "jpeg_compression"}));
  EXPECT_EQ(two->severities, (std::vector<int>{5, 1}));  // severities keep the order given
  const std::vector<SweepCase> cases = SweepCases(*two);
  ASSERT_EQ(cases.size(), 4u);
  EXPECT_EQ(cases[1].Name(), "fog severity 1");
  EXPECT_EQ(cases[2].Name(), "jpeg_compression severity 5");
}

TEST(RobustnessSweepTest, RefusesUnknownRepeatedAndOutOfRange) {
  auto unknown = ResolveSweep({"fog", "haze"}, {});
  EXPECT_EQ(unknown.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(unknown.status().message().rfind("unknown corruption 'haze'; known: brightness, dark, fog", 0), 0u)
      << unknown.status();
  EXPECT_EQ(ResolveSweep({"fog", "fog"}, {}).status().message(), "corruption 'fog' given twice");
  EXPECT_EQ(ResolveSweep({"fog"}, {6}).status().message(), "severity 6 is outside 1-5");
  EXPECT_EQ(ResolveSweep({"fog"}, {0}).status().message(), "severity 0 is outside 1-5");
  EXPECT_EQ(ResolveSweep({"fog"}, {2, 2}).status().message(), "severity 2 given twice");
}

TEST(RobustnessSweepTest, ParsesTheCommandLineForms) {
  EXPECT_EQ(ParseCorruptionList("all")->size(), 18u);
  EXPECT_EQ(ParseCorruptionList("")->size(), 18u);
  EXPECT_EQ(*ParseCorruptionList("motion_blur, fog"), (std::vector<std::string>{"fog", "motion_blur"}));
  EXPECT_NE(ParseCorruptionList("fog,haze").status().message().find("haze"), std::string::npos);
  EXPECT_EQ(ParseCorruptionList("fog,fog").status().message(), "corruption 'fog' given twice");
  EXPECT_EQ(ParseCorruptionList(" , ").status().message(), "no corruptions in ' , '");

  EXPECT_EQ(*ParseSeverityList("1-5"), (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(*ParseSeverityList("all"), (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(*ParseSeverityList("1-2,5"), (std::vector<int>{1, 2, 5}));
  EXPECT_EQ(*ParseSeverityList("4"), (std::vector<int>{4}));
  EXPECT_EQ(ParseSeverityList("0").status().message(), "severity 0 is outside 1-5");
  EXPECT_EQ(ParseSeverityList("6").status().message(), "severity 6 is outside 1-5");
  EXPECT_EQ(ParseSeverityList("4-7").status().message(), "severity range '4-7' is outside 1-5");
  EXPECT_EQ(ParseSeverityList("3-1").status().message(), "severity range '3-1' is backwards");
  EXPECT_EQ(ParseSeverityList("3,3").status().message(), "severity 3 given twice");
  EXPECT_EQ(ParseSeverityList("1-3,2").status().message(), "severity 2 given twice");
  EXPECT_EQ(ParseSeverityList("x").status().message(), "cannot read severity 'x' (use e.g. 1,3,5 or 1-5)");
}

// The loop starts cases at most `window` ahead of the one it finishes, finishes them in
// order, reports progress after each, and stops at the first error, naming the case.
TEST(RobustnessSweepTest, LoopRunsAheadByTheWindowAndStopsAtTheFirstError) {
  const std::vector<SweepCase> cases = SweepCases(ResolveSweep({"fog", "snow"}, {1, 2, 3}).value());
  std::vector<std::string> trace;
  std::vector<size_t> done;
  auto run = [&](size_t window, int fail_at) {
    trace.clear();
    done.clear();
    std::function<Status(size_t)> start = [&](size_t i) {
      trace.push_back("s" + std::to_string(i));
      return Status::Ok();
    };
    std::function<StatusOr<int>(size_t)> finish = [&](size_t i) -> StatusOr<int> {
      trace.push_back("f" + std::to_string(i));
      if (static_cast<int>(i) == fail_at) return InternalError("model failed");
      return static_cast<int>(10 * i);
    };
    std::function<void(size_t, size_t, const int&)> progress = [&](size_t d, size_t total, const int& r) {
      EXPECT_EQ(total, 6u);
      EXPECT_EQ(r, static_cast<int>(10 * (d - 1)));
      done.push_back(d);
    };
    return RunSweep<int>(cases, window, start, finish, progress);
  };
  auto one = run(1, -1);
  ASSERT_TRUE(one.ok()) << one.status();
  EXPECT_EQ(*one, (std::vector<int>{0, 10, 20, 30, 40, 50}));
  EXPECT_EQ(trace, (std::vector<std::string>{"s0", "f0", "s1", "f1", "s2", "f2", "s3", "f3", "s4", "f4", "s5", "f5"}));
  EXPECT_EQ(done, (std::vector<size_t>{1, 2, 3, 4, 5, 6}));

  ASSERT_TRUE(run(4, -1).ok());
  EXPECT_EQ(trace, (std::vector<std::string>{"s0", "s1", "s2", "s3", "f0", "s4", "f1", "s5", "f2", "f3", "f4", "f5"}));

  auto failed = run(2, 3);
  EXPECT_EQ(failed.status().code(), StatusCode::kInternal);
  EXPECT_EQ(failed.status().message(), "snow severity 1: model failed");
  EXPECT_EQ(done, (std::vector<size_t>{1, 2, 3}));
}

TEST(RobustnessSweepTest, SummaryGroupsTheScoresByCorruption) {
  // fog: abs_rel .2/.4 (mean .3), a1 .8/.6 (.7) -> DEE .3; snow: .1/.1, a1 .9/.9 -> DEE .1.
  // Reference fog .4, snow .5 -> CE .75, .2 -> mCE 47.5. Clean DEE (.1 - .9 + 1)/2 = .1 ->
  // RR .7/.9 and .9/.9 -> mRR 88.888...
  const SweepSpec spec = ResolveSweep({"snow", "fog"}, {1, 2}).value();
  const DeeTable ref{0.2, {{"fog", 0.4}, {"snow", 0.5}}};
  auto s = SummarizeSweep({0.1, 0.9}, spec, {{0.2, 0.8}, {0.4, 0.6}, {0.1, 0.9}, {0.1, 0.9}}, ref);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_EQ(s->corruptions.size(), 2u);
  EXPECT_EQ(s->corruptions[0].corruption, "fog");
  EXPECT_NEAR(s->corruptions[0].dee, 0.3, 1e-12);
  EXPECT_NEAR(s->corruptions[1].dee, 0.1, 1e-12);
  EXPECT_NEAR(s->mce, 47.5, 1e-9);
  EXPECT_NEAR(s->mrr, 100 * (0.7 / 0.9 + 1.0) / 2, 1e-9);
  EXPECT_EQ(SummarizeSweep({0.1, 0.9}, spec, {{0.2, 0.8}}, ref).status().message(), "sweep has 4 cases but 1 scores");
}

}  // namespace
}  // namespace scat::metrics
