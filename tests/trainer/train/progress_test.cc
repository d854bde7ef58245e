// The progress line, the JSONL log (cut back on resume), the loss plot, and Adam state in
// named tensors.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <torch/torch.h>

#include "core/io/image.h"
#include "tests/test_util.h"
#include "trainer/train/optimizer_state.h"
#include "trainer/train/progress.h"

namespace scat::train {
namespace {

TEST(ProgressTest, DurationsAndTheProgressLine) {
  EXPECT_EQ(FormatDuration(12.4), "12s");
  EXPECT_EQ(FormatDuration(185), "3m05s");
  EXPECT_EQ(FormatDuration(3720), "1h02m");
  EXPECT_EQ(FormatDuration(-1), "?");
  StepRecord r;
  r.step = 50;
  r.epoch = 2;
  r.loss = 0.123456;
  r.images_per_s = 3.25;
  r.data_wait_share = 0.04;
  const std::string line = ProgressLine(r, 100, 185);
  EXPECT_NE(line.find("[##########..........]"), std::string::npos) << line;
  EXPECT_NE(line.find("step 50/100"), std::string::npos) << line;
  EXPECT_NE(line.find("loss 0.1235"), std::string::npos) << line;
  EXPECT_NE(line.find("3.25 img/s"), std::string::npos) << line;
  EXPECT_NE(line.find("data 4%"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA 3m05s"), std::string::npos) << line;
}

TEST(ProgressTest, JsonlLogIsCutBackToTheResumedStep) {
  testing::TempDir dir;
  const std::string path = dir / "log.jsonl";
  {
    auto log = JsonlLog::Open(path);
    ASSERT_TRUE(log.ok());
    for (int s = 1; s <= 6; ++s) ASSERT_TRUE(log->Append({{"step", s}, {"loss", 1.0 / s}}).ok());
  }
  {
    auto log = JsonlLog::Open(path, /*keep_up_to_step=*/4);
    ASSERT_TRUE(log.ok());
    ASSERT_TRUE(log->Append({{"step", 5}, {"loss", 0.3}}).ok());
  }
  auto records = ReadJsonl(path);
  ASSERT_TRUE(records.ok());
  ASSERT_EQ(records->size(), 5u);
  EXPECT_EQ((*records)[3]["step"], 4);
  EXPECT_EQ((*records)[4]["step"], 5);
  EXPECT_DOUBLE_EQ((*records)[4]["loss"].get<double>(), 0.3);
}

TEST(ProgressTest, LossPlotIsARealPngWithTheCurveDrawn) {
  testing::TempDir dir;
  std::vector<nlohmann::json> records;
  for (int s = 1; s <= 50; ++s) records.push_back({{"step", s}, {"loss", 0.2 / s}});
  records.push_back({{"step", 50}, {"val_abs_rel", 0.3}});
  ASSERT_TRUE(WriteLossPlot(dir / "loss.png", records).ok());
  auto img = ReadImage(dir / "loss.png");
  ASSERT_TRUE(img.ok()) << img.status();
  EXPECT_EQ(img->cols, 900);
  EXPECT_EQ(img->rows, 480);
  // The loss curve's colour (BGR 180, 90, 30) covers a visible number of pixels.
  cv::Mat mask;
  cv::inRange(*img, cv::Scalar(150, 60, 0), cv::Scalar(210, 120, 60), mask);
  EXPECT_GT(cv::countNonZero(mask), 500);
  EXPECT_EQ(WriteLossPlot(dir / "empty.png", {}).code(), StatusCode::kInvalidArgument);
}

TEST(OptimizerStateTest, AdamRestoredFromTensorsTakesTheSameNextStep) {
  torch::manual_seed(0);
  torch::nn::Linear a(4, 3), b(4, 3);
  {
    torch::NoGradGuard ng;
    for (size_t i = 0; i < a->parameters().size(); ++i) b->parameters()[i].copy_(a->parameters()[i]);
  }
  torch::optim::Adam adam_a(a->parameters(), torch::optim::AdamOptions(1e-2));
  auto x = torch::randn({8, 4});
  for (int i = 0; i < 3; ++i) {
    adam_a.zero_grad();
    a->forward(x).pow(2).sum().backward();
    adam_a.step();
  }
  NamedTensors state;
  CollectAdamState(adam_a, "adam", &state);
  EXPECT_EQ(state.size(), 1u + 2 * 3u);  // lr, and step/exp_avg/exp_avg_sq for weight and bias
  // b gets a's weights and a's optimiser state, then both take one more step.
  {
    torch::NoGradGuard ng;
    for (size_t i = 0; i < a->parameters().size(); ++i) b->parameters()[i].copy_(a->parameters()[i]);
  }
  torch::optim::Adam adam_b(b->parameters(), torch::optim::AdamOptions(1.0));
  ASSERT_TRUE(LoadAdamState(&adam_b, "adam", state).ok());
  for (auto* pair : {&adam_a, &adam_b}) {
    auto& model = pair == &adam_a ? a : b;
    pair->zero_grad();
    model->forward(x).pow(2).sum().backward();
    pair->step();
  }
  for (size_t i = 0; i < a->parameters().size(); ++i) {
    EXPECT_TRUE(torch::equal(a->parameters()[i], b->parameters()[i])) << i;
  }
  // A moment of the wrong shape is refused.
  NamedTensors bad = state;
  for (auto& [n, t] : bad)
    if (n == "adam.0.0.exp_avg") t = torch::zeros({2});
  torch::optim::Adam adam_c(b->parameters(), torch::optim::AdamOptions(1e-2));
  EXPECT_EQ(LoadAdamState(&adam_c, "adam", bad).code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace scat::train
