#include "core/calib/chessboard.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/io/file.h"
#include "core/io/image.h"
#include "tests/core/calib/udacity_calibration.h"
#include "tests/test_util.h"

namespace scat {
namespace {
using testing::TempDir;

struct Camera {
  cv::Matx33d K{520, 0, 318, 0, 515, 244, 0, 0, 1};
  std::vector<double> distortion{-0.2, 0.05, 0, 0, 0};
  cv::Size size{640, 480};
};

// A 9x6 (inner corners) board of unit squares seen by `cam` from pose (rvec, tvec), board
// centred on its origin; square edges are subdivided so the distortion bends them like a lens.
// Drawn at 4x the size and area-averaged down (OpenCV's anti-aliased polygons are off by a
// fraction of a pixel, enough to bias the focal length). Returns false when part of the board
// (with a one-square white margin) leaves the image.
bool RenderBoard(const Camera& cam, cv::Vec3d rvec, cv::Vec3d tvec, cv::Mat* out) {
  const int squares_x = 10, squares_y = 7, sub = 8;
  const int ss = 4;  // supersampling: pixel centre x maps to ss * x + (ss - 1) / 2
  cv::Mat img(cam.size * ss, CV_8UC1, cv::Scalar(255));
  std::vector<cv::Point3d> outline = {{-1, -1, 0}, {squares_x + 1.0, -1, 0}, {squares_x + 1.0, squares_y + 1.0, 0},
                                      {-1, squares_y + 1.0, 0}};
  const cv::Point3d centre(squares_x / 2.0, squares_y / 2.0, 0);
  for (auto& p : outline) p -= centre;
  std::vector<cv::Point2d> projected;
  cv::projectPoints(outline, rvec, tvec, cam.K, cam.distortion, projected);
  for (const auto& p : projected)
    if (p.x < 0 || p.y < 0 || p.x >= cam.size.width || p.y >= cam.size.height) return false;
  for (int j = 0; j < squares_y; ++j) {
    for (int i = 0; i < squares_x; ++i) {
      if ((i + j) % 2) continue;
      const cv::Point2d corner[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      std::vector<cv::Point3d> edge;
      for (int k = 0; k < 4; ++k) {
        const cv::Point2d a = corner[k], b = corner[(k + 1) % 4];
        for (int s = 0; s < sub; ++s) {
          const cv::Point2d q = a + (b - a) * (static_cast<double>(s) / sub);
          edge.emplace_back(i + q.x - centre.x, j + q.y - centre.y, 0);
        }
      }
      std::vector<cv::Point2d> px;
      cv::projectPoints(edge, rvec, tvec, cam.K, cam.distortion, px);
      std::vector<cv::Point> fixed;  // 4 fractional bits (shift = 4)
      for (const auto& p : px)
        fixed.emplace_back(cvRound((ss * p.x + (ss - 1) / 2.0) * 16), cvRound((ss * p.y + (ss - 1) / 2.0) * 16));
      cv::fillPoly(img, std::vector<std::vector<cv::Point>>{fixed}, cv::Scalar(0), cv::LINE_8, 4);
    }
  }
  cv::Mat small;
  cv::resize(img, small, cam.size, 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(small, small, cv::Size(3, 3), 0.7);
  cv::cvtColor(small, *out, cv::COLOR_GRAY2BGR);
  return true;
}

TEST(ChessboardTest, RecoversKnownIntrinsicsFromSyntheticViews) {
  TempDir dir;
  const Camera cam;
  const std::vector<std::pair<cv::Vec3d, cv::Vec3d>> poses = {
      {{0, 0, 0}, {0, 0, 16}},          {{0.4, 0, 0}, {0, 0, 17}},        {{-0.4, 0, 0}, {0, 0, 17}},
      {{0, 0.45, 0}, {0, 0, 17}},       {{0, -0.45, 0}, {0, 0, 17}},      {{0.3, 0.3, 0.1}, {-2, -1, 18}},
      {{-0.3, 0.3, -0.1}, {2, 1, 18}},  {{0.3, -0.3, 0.2}, {-2, 1, 18}},  {{-0.3, -0.3, -0.2}, {2, -1, 18}},
      {{0.2, 0.1, 0.5}, {0, 0, 15}},
      // Towards the image corners, where the distortion is strongest.
      {{0.2, -0.2, 0}, {-5.5, -4, 20}}, {{-0.2, -0.2, 0}, {5.5, -4, 20}}, {{0.2, 0.2, 0}, {-5.5, 4, 20}},
      {{-0.2, 0.2, 0}, {5.5, 4, 20}}};
  std::vector<std::string> paths;
  for (size_t v = 0; v < poses.size(); ++v) {
    cv::Mat img;
    ASSERT_TRUE(RenderBoard(cam, poses[v].first, poses[v].second, &img)) << "view " << v << " leaves the image";
    paths.push_back(dir / ("view" + std::to_string(v) + ".png"));
    ASSERT_TRUE(WritePng(paths.back(), img).ok());
  }
  // A photo of another size and one without a board: both skipped, each with its reason.
  cv::Mat odd;
  ASSERT_TRUE(RenderBoard(cam, poses[0].first, poses[0].second, &odd));
  cv::resize(odd, odd, cv::Size(641, 481));
  paths.push_back(dir / "odd_size.png");
  ASSERT_TRUE(WritePng(paths.back(), odd).ok());
  paths.push_back(dir / "blank.png");
  ASSERT_TRUE(WritePng(paths.back(), cv::Mat(cam.size, CV_8UC3, cv::Scalar::all(255))).ok());

  auto calib = CalibrateChessboard(paths, ChessboardOptions{});
  ASSERT_TRUE(calib.ok()) << calib.status();
  const CameraCalibration& c = *calib;
  std::printf("synthetic: %zu views, rms %.3f px, fx %.2f fy %.2f cx %.2f cy %.2f k1 %.4f k2 %.4f\n", c.used.size(),
              c.rms_px, c.K(0, 0), c.K(1, 1), c.K(0, 2), c.K(1, 2), c.distortion[0], c.distortion[1]);
  EXPECT_EQ(c.used.size(), poses.size());
  ASSERT_EQ(c.per_view_rms_px.size(), c.used.size());
  ASSERT_EQ(c.skipped.size(), 2u);
  EXPECT_EQ(c.skipped[0].path, dir / "odd_size.png");
  EXPECT_NE(c.skipped[0].reason.find("size 641x481 differs"), std::string::npos) << c.skipped[0].reason;
  EXPECT_EQ(c.skipped[1].path, dir / "blank.png");
  EXPECT_NE(c.skipped[1].reason.find("not found"), std::string::npos) << c.skipped[1].reason;
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_NEAR(c.K(0, 0), cam.K(0, 0), 0.01 * cam.K(0, 0));
  EXPECT_NEAR(c.K(1, 1), cam.K(1, 1), 0.01 * cam.K(1, 1));
  EXPECT_NEAR(c.K(0, 2), cam.K(0, 2), 3.0);
  EXPECT_NEAR(c.K(1, 2), cam.K(1, 2), 3.0);
  EXPECT_NEAR(c.distortion[0], cam.distortion[0], 0.03);
  EXPECT_LT(c.rms_px, 0.5);
}

TEST(ChessboardTest, FewerThanThreeBoardsIsInvalidArgument) {
  TempDir dir;
  std::vector<std::string> paths;
  for (int i = 0; i < 4; ++i) {
    paths.push_back(dir / ("blank" + std::to_string(i) + ".png"));
    ASSERT_TRUE(WritePng(paths.back(), cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(200))).ok());
  }
  paths.push_back(dir / "missing.png");
  auto calib = CalibrateChessboard(paths, ChessboardOptions{});
  EXPECT_EQ(calib.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(calib.status().message().find("missing.png"), std::string::npos) << calib.status();
  ChessboardOptions bad;
  bad.cols = 1;
  EXPECT_EQ(CalibrateChessboard(paths, bad).status().code(), StatusCode::kInvalidArgument);
}

TEST(ChessboardTest, JsonRoundTripAndErrors) {
  TempDir dir;
  CameraCalibration c;
  c.K = cv::Matx33d(1000.5, 0, 640.25, 0, 998.75, 360.5, 0, 0, 1);
  c.distortion = {-0.25, 0.1, 0.001, -0.002, 0.01};
  c.width = 1280;
  c.height = 720;
  c.rms_px = 0.42;
  c.used = {"a.jpg", "b.jpg"};
  c.per_view_rms_px = {0.4, 0.44};
  c.skipped = {{"c.jpg", "chessboard corners (9x6 inner) not found"}};
  ASSERT_TRUE(WriteCalibrationJson(dir / "camera.json", c).ok());
  auto back = ReadCalibrationJson(dir / "camera.json");
  ASSERT_TRUE(back.ok()) << back.status();
  for (int i = 0; i < 9; ++i) EXPECT_EQ(back->K.val[i], c.K.val[i]);
  EXPECT_EQ(back->distortion, c.distortion);
  EXPECT_EQ(back->width, 1280);
  EXPECT_EQ(back->height, 720);
  EXPECT_EQ(back->rms_px, 0.42);
  EXPECT_EQ(back->used, c.used);
  EXPECT_EQ(back->per_view_rms_px, c.per_view_rms_px);
  ASSERT_EQ(back->skipped.size(), 1u);
  EXPECT_EQ(back->skipped[0].reason, c.skipped[0].reason);

  EXPECT_EQ(ReadCalibrationJson(dir / "none.json").status().code(), StatusCode::kNotFound);
  ASSERT_TRUE(WriteFileAtomic(dir / "bad.json", "{\"width\": 10").ok());
  EXPECT_EQ(ReadCalibrationJson(dir / "bad.json").status().code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(WriteFileAtomic(dir / "short.json",
                              R"({"width": 10, "height": 10, "K": [[1,0,5],[0,1,5],[0,0,1]], "distortion": [0, 0]})")
                  .ok());
  EXPECT_EQ(ReadCalibrationJson(dir / "short.json").status().code(), StatusCode::kInvalidArgument);
}

TEST(ChessboardTest, VideoIntrinsicsFileHasTheTrainerFormat) {
  TempDir dir;
  ASSERT_TRUE(WriteVideoIntrinsics(dir / "intrinsics.txt", 720.5, 700.25, 320, 96.5, 640, 192).ok());
  auto text = ReadFile(dir / "intrinsics.txt");
  ASSERT_TRUE(text.ok());
  std::istringstream lines(*text);
  std::string line;
  std::vector<std::string> data;
  while (std::getline(lines, line))
    if (!line.empty() && line[0] != '#') data.push_back(line);
  ASSERT_EQ(data.size(), 1u) << *text;
  std::istringstream in(data[0]);
  double v[6];
  std::string extra;
  ASSERT_TRUE(in >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5]);
  EXPECT_FALSE(in >> extra);
  EXPECT_DOUBLE_EQ(v[0], 720.5);
  EXPECT_DOUBLE_EQ(v[1], 700.25);
  EXPECT_DOUBLE_EQ(v[2], 320);
  EXPECT_DOUBLE_EQ(v[3], 96.5);
  EXPECT_EQ(v[4], 640);
  EXPECT_EQ(v[5], 192);
  EXPECT_EQ(WriteVideoIntrinsics(dir / "x.txt", 0, 1, 0, 0, 640, 192).code(), StatusCode::kInvalidArgument);
}

TEST(ChessboardTest, UdacityDashcamPhotos) {
  SCAT_REQUIRE_SHARED(testing::kUdacityCalibrationDir);
  const auto& calib = testing::UdacityCalibration();
  ASSERT_TRUE(calib.ok()) << calib.status();
  const CameraCalibration& c = *calib;
  std::printf("udacity: %zu views used, %zu skipped, %dx%d, rms %.3f px\n", c.used.size(), c.skipped.size(), c.width,
              c.height, c.rms_px);
  std::printf("  K fx %.2f fy %.2f cx %.2f cy %.2f; dist k1 %.5f k2 %.5f p1 %.5f p2 %.5f k3 %.5f\n", c.K(0, 0),
              c.K(1, 1), c.K(0, 2), c.K(1, 2), c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3],
              c.distortion[4]);
  for (size_t i = 0; i < c.used.size(); ++i)
    std::printf("  %s rms %.3f\n", std::filesystem::path(c.used[i]).filename().c_str(), c.per_view_rms_px[i]);
  for (const auto& s : c.skipped)
    std::printf("  skipped %s: %s\n", std::filesystem::path(s.path).filename().c_str(), s.reason.c_str());
  EXPECT_GE(c.used.size(), 15u);
  EXPECT_EQ(c.width, 1280);
  EXPECT_EQ(c.height, 720);
  int size_skips = 0;
  for (const auto& s : c.skipped) {
    const std::string name = std::filesystem::path(s.path).filename().string();
    if (name == "calibration7.jpg" || name == "calibration15.jpg") {
      EXPECT_NE(s.reason.find("size 1281x721 differs"), std::string::npos) << name << ": " << s.reason;
      ++size_skips;
    }
  }
  EXPECT_EQ(size_skips, 2);
  EXPECT_LT(c.rms_px, 1.5);
  EXPECT_LT(c.distortion[0], -0.1);  // barrel distortion
}

}  // namespace
}  // namespace scat
