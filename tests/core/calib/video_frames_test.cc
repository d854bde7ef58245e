#include "core/io/video_frames.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <sstream>

#include "core/io/file.h"
#include "core/io/image.h"
#include "tests/core/calib/udacity_calibration.h"
#include "tests/test_util.h"

namespace scat {
namespace {
namespace fs = std::filesystem;
using testing::TempDir;

// 30 frames of 320x240 at 10 fps: a texture sliding 8 px a frame, except frames 10-19, which
// all show the texture where frame 10 does (the car stands still).
bool WriteSyntheticVideo(const std::string& path) {
  cv::Mat noise(60, 160, CV_8UC3), texture;
  cv::RNG(7).fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::resize(noise, texture, cv::Size(640, 240), 0, 0, cv::INTER_NEAREST);
  cv::GaussianBlur(texture, texture, cv::Size(3, 3), 0.8);
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(320, 240));
  if (!writer.isOpened()) return false;
  for (int k = 0; k < 30; ++k) {
    const int step = k < 10 ? k : k < 20 ? 10 : k - 9;
    writer.write(texture(cv::Rect(8 * step, 0, 320, 240)).clone());
  }
  writer.release();
  return cv::VideoCapture(path).isOpened();
}

CameraCalibration PinholeCalibration() {
  CameraCalibration c;
  c.K = cv::Matx33d(300, 0, 160, 0, 300, 120, 0, 0, 1);
  c.width = 320;
  c.height = 240;
  return c;
}

// The one data line of an intrinsics file (the trainer's ReadVideoIntrinsics format).
bool ParseIntrinsics(const std::string& path, double v[6]) {
  auto text = ReadFile(path);
  if (!text.ok()) return false;
  std::istringstream lines(*text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string extra;
    return (in >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5]) && !(in >> extra);
  }
  return false;
}

int CountPngs(const std::string& folder) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(folder)) n += e.path().extension() == ".png";
  return n;
}

TEST(VideoFramesTest, SkipsStandstillCropsResizesAndCaches) {
  TempDir dir;
  const std::string video = dir / "drive.avi";
  if (!WriteSyntheticVideo(video)) GTEST_SKIP() << "no OpenCV video writer/reader for MJPG .avi; skipping";
  VideoFrameOptions o;
  o.calibration = PinholeCalibration();
  o.crop_bottom_fraction = 0.1;  // 24 of 240 rows
  o.width = 160;
  o.height = 96;
  const std::string out = dir / "frames";
  auto s = ExtractVideoFrames(video, out, o);
  ASSERT_TRUE(s.ok()) << s.status();
  std::printf("synthetic video: decoded %d written %d static %d, intrinsics %.3f %.3f %.3f %.3f\n", s->decoded,
              s->written, s->skipped_static, s->fx, s->fy, s->cx, s->cy);
  EXPECT_FALSE(s->from_cache);
  EXPECT_EQ(s->decoded, 30);
  EXPECT_GE(s->skipped_static, 9);
  EXPECT_LE(s->skipped_static, 10);
  EXPECT_EQ(s->written, s->decoded - s->skipped_static);
  EXPECT_EQ(s->video_width, 320);
  EXPECT_EQ(s->video_height, 240);
  EXPECT_EQ(s->calibration_scale, 1);
  EXPECT_EQ(s->width, 160);
  EXPECT_EQ(s->height, 96);
  EXPECT_EQ(CountPngs(out), s->written);
  auto first = ReadImage(out + "/000000.png");
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->cols, 160);
  EXPECT_EQ(first->rows, 96);

  // Zero distortion: the new camera matrix is K; the crop keeps the origin (cy in pixels
  // stays 120 of 216 rows), the resize scales x by 160/320 and y by 96/216.
  double v[6];
  ASSERT_TRUE(ParseIntrinsics(out + "/intrinsics.txt", v));
  EXPECT_EQ(v[4], 160);
  EXPECT_EQ(v[5], 96);
  EXPECT_NEAR(v[0], 150, 1.5);
  EXPECT_NEAR(v[1], 300.0 * 96 / 216, 1.5);
  EXPECT_NEAR(v[2], 80, 1.0);
  EXPECT_NEAR(v[3], 120.0 * 96 / 216, 1.0);
  EXPECT_NEAR(v[0], s->fx, 1e-5);
  EXPECT_NEAR(v[3], s->cy, 1e-5);
  EXPECT_NEAR(v[3] / v[5], 120.0 / 216, 0.01);  // normalised cy grows with the bottom crop

  auto again = ExtractVideoFrames(video, out, o);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_TRUE(again->from_cache);
  EXPECT_EQ(again->decoded, s->decoded);
  EXPECT_EQ(again->written, s->written);
  EXPECT_EQ(again->skipped_static, s->skipped_static);

  // Other options: extracted anew; back to the first ones: anew again, and the longer run's
  // extra frames are gone (the trainer reads every image of the folder).
  VideoFrameOptions all = o;
  all.min_motion = 0;
  auto every = ExtractVideoFrames(video, out, all);
  ASSERT_TRUE(every.ok()) << every.status();
  EXPECT_FALSE(every->from_cache);
  EXPECT_EQ(every->written, 30);
  auto back = ExtractVideoFrames(video, out, o);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_FALSE(back->from_cache);
  EXPECT_EQ(back->written, s->written);
  EXPECT_EQ(CountPngs(out), s->written);
}

TEST(VideoFramesTest, EveryNthAndMaxFrames) {
  TempDir dir;
  const std::string video = dir / "drive.avi";
  if (!WriteSyntheticVideo(video)) GTEST_SKIP() << "no OpenCV video writer/reader for MJPG .avi; skipping";
  VideoFrameOptions o;
  o.intrinsics = NormalizedIntrinsics{0.9, 1.2, 0.5, 0.5};
  o.crop_bottom_fraction = 0;
  o.min_motion = 0;
  o.every_nth = 3;
  o.max_frames = 5;
  auto s = ExtractVideoFrames(video, dir / "frames", o);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->written, 5);
  EXPECT_EQ(s->decoded, 13);  // frames 1, 4, 7, 10, 13 (1-based) written
  EXPECT_EQ(s->skipped_every_nth, 8);
  EXPECT_EQ(s->width, 320);
  EXPECT_EQ(s->height, 240);
  EXPECT_DOUBLE_EQ(s->fx, 0.9 * 320);
  EXPECT_DOUBLE_EQ(s->fy, 1.2 * 240);
}

TEST(VideoFramesTest, Errors) {
  TempDir dir;
  VideoFrameOptions o;
  o.calibration = PinholeCalibration();
  EXPECT_EQ(ExtractVideoFrames(dir / "none.mp4", dir / "f", o).status().code(), StatusCode::kNotFound);
  ASSERT_TRUE(WriteFileAtomic(dir / "junk.avi", "not a video at all").ok());
  EXPECT_EQ(ExtractVideoFrames(dir / "junk.avi", dir / "f", o).status().code(), StatusCode::kInvalidArgument);
  VideoFrameOptions crop = o;
  crop.crop_bottom_fraction = 0.7;
  EXPECT_EQ(ExtractVideoFrames(dir / "junk.avi", dir / "f", crop).status().code(), StatusCode::kInvalidArgument);
  VideoFrameOptions size = o;
  size.width = -640;
  size.height = 192;
  EXPECT_EQ(ExtractVideoFrames(dir / "junk.avi", dir / "f", size).status().code(), StatusCode::kInvalidArgument);
  auto none = ExtractVideoFrames(dir / "junk.avi", dir / "f", VideoFrameOptions{});
  EXPECT_EQ(none.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(none.status().message().find("calibration"), std::string::npos) << none.status();
}

TEST(VideoFramesTest, UdacityDashcamVideo) {
  SCAT_REQUIRE_SHARED(testing::kUdacityCalibrationDir);
  SCAT_REQUIRE_SHARED("data/udacity_dashcam/video/test_video.mp4");
  const std::string video = testing::SharedDir() + "/data/udacity_dashcam/video/test_video.mp4";
  if (!cv::VideoCapture(video).isOpened()) GTEST_SKIP() << "OpenCV cannot decode mp4 here; skipping";
  const auto& calib = testing::UdacityCalibration();
  ASSERT_TRUE(calib.ok()) << calib.status();
  TempDir dir;
  VideoFrameOptions o;
  o.calibration = *calib;
  o.width = 640;
  o.height = 192;
  auto s = ExtractVideoFrames(video, dir / "frames", o);
  ASSERT_TRUE(s.ok()) << s.status();
  std::printf("test_video.mp4: %dx%d %.2f fps, decoded %d written %d static %d; fx %.2f fy %.2f cx %.2f cy %.2f\n",
              s->video_width, s->video_height, s->fps, s->decoded, s->written, s->skipped_static, s->fx, s->fy, s->cx,
              s->cy);
  EXPECT_GT(s->written, 20);
  EXPECT_EQ(s->width, 640);
  EXPECT_EQ(s->height, 192);
  double v[6];
  ASSERT_TRUE(ParseIntrinsics(dir / "frames/intrinsics.txt", v));
  EXPECT_EQ(v[4], 640);
  EXPECT_EQ(v[5], 192);
  auto frame = ReadImage(dir / "frames/000000.png");
  ASSERT_TRUE(frame.ok()) << frame.status();
  EXPECT_EQ(frame->cols, 640);
  EXPECT_EQ(frame->rows, 192);
}

}  // namespace
}  // namespace scat
