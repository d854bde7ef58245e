// The kitti_text fuzz target (fuzz/kitti_text_fuzz.cc) replayed in the ordinary build: valid
// seeds (a split file, poses, a cam-to-cam and a velo-to-cam calibration written by the
// project's own Format functions) parse, and 3,000 deterministic mutants of each run through
// the target, whose round-trip properties abort the test on any violation. scripts/fuzz.sh runs
// the same target under libFuzzer with AddressSanitizer and UBSan.
#include <gtest/gtest.h>

#include "fuzz/kitti_text_fuzz.cc"
#include "fuzz/mutate.h"

namespace scat::kitti {
namespace {

std::vector<std::string> Seeds() {
  CamToCamCalibration cam;
  for (int c = 0; c < 4; ++c) {
    RectifiedCamera r;
    r.width = 1242;
    r.height = 375;
    r.P_rect = {721.5377, 0, 609.5593, 44.85728 - 100.0 * c, 0, 721.5377, 172.854, 0.2163791, 0, 0, 1, 0.002745884};
    cam.cameras[c] = r;
  }
  VeloToCamCalibration velo;
  velo.R = {7.533745e-03, -9.999714e-01, -6.166020e-04, 1.480249e-02, 7.280733e-04, -9.998902e-01, 9.998621e-01, 7.523790e-03, 1.480755e-02};
  velo.T = {-4.069766e-03, -7.631618e-02, -2.717806e-01};
  std::vector<Mat34> poses = {{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}, {1, 0, 0.001, 0.01, 0, 1, 0, 0, -0.001, 0, 1, 1.37}};
  return {FormatSplit({{"2011_09_26/2011_09_26_drive_0001_sync", 3, 'l'}, {"2000_01_01/2000_01_01_drive_0002_sync", 17, 'r'}}),
          FormatPoses(poses), FormatCamToCam(cam), FormatVeloToCam(velo)};
}

TEST(KittiTextFuzzReplay, SeedsParseAndMutantsKeepTheProperties) {
  const auto seeds = Seeds();
  EXPECT_TRUE(ParseSplit(seeds[0]).ok());
  EXPECT_EQ(ParseSplit(seeds[0])->size(), 2u);
  EXPECT_TRUE(ParsePoses(seeds[1]).ok());
  auto cam = ParseCamToCam(seeds[2]);
  ASSERT_TRUE(cam.ok()) << cam.status();
  EXPECT_EQ(cam->cameras.size(), 4u);
  EXPECT_TRUE(ParseVeloToCam(seeds[3]).ok()) << ParseVeloToCam(seeds[3]).status();
  const auto r = fuzz::Replay(seeds, 3000, LLVMFuzzerTestOneInput, [](const std::string& in) {
    return ParseSplit(in).ok() || ParsePoses(in).ok() || ParseCamToCam(in).ok();
  });
  ASSERT_EQ(r.failed, 0);
  EXPECT_EQ(r.total, 12000);
  EXPECT_GT(r.accepted, 0);        // the mutants reach the parsers' success paths ...
  EXPECT_LT(r.accepted, r.total);  // ... and their error paths
}

}  // namespace
}  // namespace scat::kitti
