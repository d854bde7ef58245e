// Unit tests of the corruption registry: listing, errors, determinism per seed, thread-safety,
// recorded draws, the NumPy-legacy RNG and the Pillow resampler.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <thread>

#include "core/corrupt/corruption.h"
#include "core/corrupt/numpy_random.h"
#include "core/corrupt/pil_resample.h"

namespace scat::corrupt {
namespace {

cv::Mat TestImage(int w = 96, int h = 40) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      m.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t((x * 7 + y * 3) % 256), uint8_t((x * x + y) % 251),
                                        uint8_t(128 + 100 * std::sin(0.2 * x + 0.1 * y)));
  return m;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(NumpyRandomTest, MatchesNumpyLegacySeed42) {
  // np.random.seed(42): random() = 0.3745401188473625, then 0.9507143064099162;
  // uniform(-45, 45) is motion_blur's recorded angle; randint(5) picks frost texture 3.
  NumpyRandom r(42);
  EXPECT_DOUBLE_EQ(r.RandomSample(), 0.3745401188473625);
  EXPECT_DOUBLE_EQ(r.RandomSample(), 0.9507143064099162);
  EXPECT_DOUBLE_EQ(NumpyRandom(42).Uniform(-45, 45), -11.291389303737375);
  EXPECT_EQ(NumpyRandom(42).RandInt(0, 5), 3);
  // np.random.seed(42); np.random.normal() = 0.4967141530112327, then -0.13826430117118466.
  NumpyRandom g(42);
  EXPECT_DOUBLE_EQ(g.Gauss(), 0.4967141530112327);
  EXPECT_DOUBLE_EQ(g.Gauss(), -0.13826430117118466);
}

TEST(NumpyRandomTest, PoissonMeansAreRight) {
  NumpyRandom r(7);
  for (double lam : {0.5, 3.0, 25.0, 600.0}) {
    double sum = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) sum += double(r.Poisson(lam));
    EXPECT_NEAR(sum / n, lam, 5 * std::sqrt(lam / n)) << lam;
  }
  EXPECT_EQ(r.Poisson(0.0), 0);
}

TEST(CorruptionRegistryTest, ListsEighteenInThreeGroupsOfSix) {
  const auto& all = ListCorruptions();
  ASSERT_EQ(all.size(), 18u);
  int groups[3] = {0, 0, 0}, deterministic = 0;
  for (const auto& c : all) {
    groups[int(c.group)]++;
    deterministic += c.deterministic;
  }
  EXPECT_EQ(groups[0], 6);
  EXPECT_EQ(groups[1], 6);
  EXPECT_EQ(groups[2], 6);
  EXPECT_EQ(deterministic, 7);
  EXPECT_EQ(all.front().name, "brightness");
  EXPECT_EQ(all.back().name, "jpeg_compression");
  EXPECT_STREQ(GroupName(FindCorruption("snow")->group), "weather & lighting");
  EXPECT_STREQ(GroupName(FindCorruption("color_quant")->group), "sensor & movement");
  EXPECT_STREQ(GroupName(FindCorruption("iso_noise")->group), "data & processing");
}

TEST(CorruptionRegistryTest, ErrorsAreClear) {
  const cv::Mat img = TestImage();
  auto unknown = Corrupt(img, "rain", 1);
  EXPECT_EQ(unknown.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("unknown corruption 'rain'"), std::string::npos);
  EXPECT_NE(unknown.status().message().find("brightness"), std::string::npos);  // lists the known ones
  for (int s : {0, 6, -1}) {
    auto r = Corrupt(img, "fog", s);
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find("severity must be 1-5"), std::string::npos);
  }
  auto empty = Corrupt(cv::Mat(), "fog", 1);
  EXPECT_EQ(empty.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(empty.status().message().find("empty image"), std::string::npos);
  auto gray = Corrupt(cv::Mat(8, 8, CV_8UC1, cv::Scalar(3)), "fog", 1);
  EXPECT_EQ(gray.status().code(), StatusCode::kInvalidArgument);
  auto wide = Corrupt(cv::Mat(8, 8, CV_32FC3), "fog", 1);
  EXPECT_EQ(wide.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ResizeLanczos(cv::Mat(), 640, 192).status().code(), StatusCode::kInvalidArgument);
  CorruptOptions bad;
  bad.draws.frost_texture = 9;
  EXPECT_EQ(Corrupt(img, "frost", 1, bad).status().code(), StatusCode::kInvalidArgument);
}

TEST(CorruptionRegistryTest, AllCasesRunOnOddSizesAndKeepShape) {
  for (const cv::Mat& img : {TestImage(96, 40), TestImage(33, 17), TestImage(1, 1), TestImage(3, 2)}) {
    for (const auto& c : ListCorruptions())
      for (int s = 1; s <= 5; ++s) {
        auto r = Corrupt(img, c.name, s);
        ASSERT_TRUE(r.ok()) << c.name << " " << s << ": " << r.status();
        EXPECT_EQ(r->size(), img.size()) << c.name;
        EXPECT_EQ(r->type(), CV_8UC3) << c.name;
        if (img.cols > 8) {
          EXPECT_FALSE(Same(*r, img)) << c.name << " " << s << " did nothing";
        }
      }
  }
}

TEST(CorruptionRegistryTest, DeterministicPerSeedAndSeedMattersForRandomOnes) {
  const cv::Mat img = TestImage();
  for (const auto& c : ListCorruptions()) {
    CorruptOptions a, b;
    a.seed = 3;
    b.seed = 4;
    auto r1 = Corrupt(img, c.name, 3, a), r2 = Corrupt(img, c.name, 3, a), r3 = Corrupt(img, c.name, 3, b);
    ASSERT_TRUE(r1.ok() && r2.ok() && r3.ok()) << c.name;
    EXPECT_TRUE(Same(*r1, *r2)) << c.name << " is not deterministic for a fixed seed";
    EXPECT_EQ(Same(*r1, *r3), c.deterministic) << c.name;
  }
}

TEST(CorruptionRegistryTest, ThreadSafe) {
  const cv::Mat img = TestImage();
  std::vector<cv::Mat> serial;
  for (const auto& c : ListCorruptions()) serial.push_back(*Corrupt(img, c.name, 2));
  std::vector<cv::Mat> parallel(serial.size());
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (size_t i = t; i < parallel.size(); i += 4) parallel[i] = *Corrupt(img, ListCorruptions()[i].name, 2);
    });
  for (auto& t : threads) t.join();
  for (size_t i = 0; i < serial.size(); ++i) EXPECT_TRUE(Same(serial[i], parallel[i])) << ListCorruptions()[i].name;
}

TEST(CorruptionRegistryTest, RecordedDrawsOverrideTheStream) {
  const cv::Mat img = TestImage();
  CorruptOptions a, b;
  a.seed = 1;
  b.seed = 2;
  a.draws.angle_deg = b.draws.angle_deg = 30.0;
  EXPECT_TRUE(Same(*Corrupt(img, "motion_blur", 2, a), *Corrupt(img, "motion_blur", 2, b)));
  a.draws.frost_texture = b.draws.frost_texture = 1;
  a.draws.frost_crop_row = b.draws.frost_crop_row = 5;
  a.draws.frost_crop_col = b.draws.frost_crop_col = 6;
  EXPECT_TRUE(Same(*Corrupt(img, "frost", 2, a), *Corrupt(img, "frost", 2, b)));
}

TEST(PilResampleTest, BoxAndLanczosKeepConstantsAndNearestRepeats) {
  cv::Mat flat(50, 70, CV_8UC3, cv::Scalar(10, 200, 77));
  for (auto f : {PilFilter::kBox, PilFilter::kLanczos}) {
    cv::Mat r = PilResize(flat, 31, 19, f);
    EXPECT_TRUE(Same(r, cv::Mat(19, 31, CV_8UC3, cv::Scalar(10, 200, 77))));
  }
  cv::Mat tiny(1, 2, CV_8UC3);
  tiny.at<cv::Vec3b>(0, 0) = {1, 2, 3};
  tiny.at<cv::Vec3b>(0, 1) = {4, 5, 6};
  cv::Mat up = PilResize(tiny, 4, 2, PilFilter::kNearest);
  EXPECT_EQ(up.at<cv::Vec3b>(1, 1), cv::Vec3b(1, 2, 3));
  EXPECT_EQ(up.at<cv::Vec3b>(0, 2), cv::Vec3b(4, 5, 6));
}

TEST(FrostTexturesTest, ProceduralSetIsSharedAndMissingFolderIsNotFound) {
  auto a = FrostTextures::Procedural(), b = FrostTextures::Procedural();
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(a->count(), 6);
  for (int i = 0; i < a->count(); ++i) {
    EXPECT_EQ(a->texture(i).type(), CV_8UC3);
    const double mean = cv::mean(a->texture(i))[0];
    EXPECT_GT(mean, 20);
    EXPECT_LT(mean, 200);
  }
  EXPECT_EQ(FrostTextures::Load("/nonexistent/frost").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace scat::corrupt
