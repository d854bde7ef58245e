// Parity of the corruption library with the original KITTI-C code, on the reference frame in
// ../shared/data/kittic_reference (see its README): deterministic cases >= 40 dB against the
// reference images, frost / motion_blur / snow with the recorded draws >= 35 dB, and every
// random case, with the library's own draws, within tolerances.json's psnr_tolerance_db of the
// reference's PSNR against the clean frame.
//
// A case that cannot reach its bar goes into KnownFailures() with the reason; the test then
// reports it as skipped with the measured number instead of failing (bars are never loosened).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <map>

#include "core/corrupt/corruption.h"
#include "core/io/image.h"
#include "tests/core/corrupt/read_rgb.h"
#include "tests/test_util.h"

namespace scat::corrupt {
namespace {

const char* kRef = "data/kittic_reference";

// "<corruption>/<severity>" -> why it cannot reach its bar. Empty: every case passes.
const std::map<std::string, std::string>& KnownFailures() {
  static const std::map<std::string, std::string> kKnown = {};
  return kKnown;
}

double Psnr(const cv::Mat& a, const cv::Mat& b) {
  double mse = 0;
  const uint8_t* p = a.ptr<uint8_t>(0);
  const uint8_t* q = b.ptr<uint8_t>(0);
  const size_t n = a.total() * a.channels();
  for (size_t i = 0; i < n; ++i) {
    const double d = double(p[i]) - q[i];
    mse += d * d;
  }
  mse /= n;
  return mse == 0 ? INFINITY : 10 * std::log10(255. * 255. / mse);
}

using ::scat::testing::ReadRgb;

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f);
}

class KittiCParityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SCAT_REQUIRE_SHARED(kRef);
    SCAT_REQUIRE_SHARED("data/frost");
    dir_ = testing::SharedDir() + "/" + kRef;
    stats_ = ReadJson(dir_ + "/stats.json");
    tol_ = ReadJson(dir_ + "/tolerances.json");
    clean_ = ReadRgb(dir_ + "/clean.png");
    auto t = FrostTextures::Load(testing::SharedDir() + "/data/frost");
    ASSERT_TRUE(t.ok()) << t.status();
    textures_ = *t;
  }

  // Checks `value >= bar` (or |value - target| <= tol), or reports a known failure as skipped.
  void Check(const std::string& key, bool ok, const std::string& what) {
    auto it = KnownFailures().find(key);
    if (it != KnownFailures().end()) {
      skipped_ += key + " (" + what + "; " + it->second + ") ";
      return;
    }
    EXPECT_TRUE(ok) << key << ": " << what;
  }
  void ReportSkips() {
    if (!skipped_.empty()) GTEST_SKIP() << "known-failing cases: " << skipped_;
  }

  std::string dir_;
  nlohmann::json stats_, tol_;
  cv::Mat clean_;
  std::shared_ptr<const FrostTextures> textures_;
  std::string skipped_;
};

TEST_F(KittiCParityTest, DeterministicCasesMatchReferenceImages) {
  int exact = 0, n = 0;
  for (const auto& c : ListCorruptions()) {
    if (!c.deterministic) continue;
    for (int s = 1; s <= 5; ++s) {
      const auto& e = stats_["corruptions"][c.name][std::to_string(s)];
      ASSERT_TRUE(e["deterministic"].get<bool>()) << c.name;
      const cv::Mat ref = ReadRgb(dir_ + "/" + e["file"].get<std::string>());
      auto out = Corrupt(clean_, c.name, s);
      ASSERT_TRUE(out.ok()) << out.status();
      const double psnr = Psnr(*out, ref);
      exact += std::isinf(psnr);
      ++n;
      Check(c.name + "/" + std::to_string(s), psnr >= 40.0, "PSNR vs reference " + std::to_string(psnr) + " dB, bar 40");
    }
  }
  EXPECT_EQ(n, 35);
  std::cout << "[ info ] deterministic: " << exact << " of " << n << " cases bit-exact\n";
  ReportSkips();
}

TEST_F(KittiCParityTest, RecordedDrawCasesMatchReferenceImages) {
  for (const std::string name : {"frost", "motion_blur", "snow"}) {
    for (int s = 1; s <= 5; ++s) {
      const auto& e = stats_["corruptions"][name][std::to_string(s)];
      CorruptOptions o;
      o.frost_textures = textures_;
      if (name == "frost") {
        o.draws.frost_texture = e["frost_texture"].get<int>();
        o.draws.frost_crop_row = e["frost_crop_yx"][0].get<int>();
        o.draws.frost_crop_col = e["frost_crop_yx"][1].get<int>();
        o.seed = 999;  // the draws, not the seed, must decide
      } else {
        o.draws.angle_deg = e["angle_deg"].get<double>();
        if (name == "motion_blur") o.seed = 999;  // snow's layer still comes from seed 42
      }
      const cv::Mat ref = ReadRgb(dir_ + "/" + e["file"].get<std::string>());
      auto out = Corrupt(clean_, name, s, o);
      ASSERT_TRUE(out.ok()) << out.status();
      const double psnr = Psnr(*out, ref);
      std::cout << "[ info ] " << name << "/" << s << " with recorded draws: " << psnr << " dB\n";
      Check(name + "/" + std::to_string(s), psnr >= 35.0, "PSNR vs reference " + std::to_string(psnr) + " dB, bar 35");
    }
  }
  ReportSkips();
}

// The library's own draws: seed 42 (the reference's) and seed 1234 (a different stream, so that
// the check is statistical and not only a replay of the reference's numbers).
TEST_F(KittiCParityTest, RandomCasesMatchReferencePsnrWithinTolerance) {
  int n = 0;
  for (uint32_t seed : {42u, 1234u}) {
    for (const auto& c : ListCorruptions()) {
      if (c.deterministic) continue;
      for (int s = 1; s <= 5; ++s) {
        const std::string key = c.name + "/" + std::to_string(s);
        const double ref_psnr = stats_["corruptions"][c.name][std::to_string(s)]["psnr_db"].get<double>();
        const double tol = tol_["cases"][key]["psnr_tolerance_db"].get<double>();
        CorruptOptions o;
        o.seed = seed;
        o.frost_textures = textures_;
        auto out = Corrupt(clean_, c.name, s, o);
        ASSERT_TRUE(out.ok()) << out.status();
        const double psnr = Psnr(*out, clean_);
        ++n;
        Check(key, std::fabs(psnr - ref_psnr) <= tol,
              "seed " + std::to_string(seed) + ": PSNR vs clean " + std::to_string(psnr) + " dB, reference " +
                  std::to_string(ref_psnr) + " +- " + std::to_string(tol));
      }
    }
  }
  EXPECT_EQ(n, 110);
  ReportSkips();
}

TEST_F(KittiCParityTest, Seed42ReproducesTheReferencePixelsOfReproducibleCases) {
  // Stronger than the issue asks (statistical parity), recorded so a regression shows: with the
  // same seed the NumPy-legacy stream gives the reference's pixels.
  int exact = 0, n = 0;
  for (const auto& c : ListCorruptions()) {
    for (int s = 1; s <= 5; ++s) {
      const auto& e = stats_["corruptions"][c.name][std::to_string(s)];
      if (!e["reproducible_with_seed_42"].get<bool>()) continue;
      CorruptOptions o;
      o.frost_textures = textures_;
      auto out = Corrupt(clean_, c.name, s, o);
      ASSERT_TRUE(out.ok());
      const double psnr = Psnr(*out, ReadRgb(dir_ + "/" + e["file"].get<std::string>()));
      ++n;
      exact += std::isinf(psnr);
      EXPECT_GE(psnr, 40.0) << c.name << "/" << s;
    }
  }
  std::cout << "[ info ] seed 42: " << exact << " of " << n << " reproducible cases bit-exact\n";
}

}  // namespace
}  // namespace scat::corrupt
