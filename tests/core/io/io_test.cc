#include <gtest/gtest.h>
#include <torch/torch.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

#include "core/io/colormap.h"
#include "core/io/depth_png.h"
#include "core/io/file.h"
#include "core/io/image.h"
#include "core/io/npy.h"
#include "tests/test_util.h"

namespace scat {
namespace {
namespace fs = std::filesystem;
using testing::TempDir;

TEST(FileTest, AtomicWriteReplacesAndLeavesNoTemp) {
  TempDir dir;
  std::string p = dir / "sub/x.bin";
  ASSERT_TRUE(WriteFileAtomic(p, "first").ok());
  ASSERT_TRUE(WriteFileAtomic(p, "second").ok());
  EXPECT_EQ(*ReadFile(p), "second");
  int n = 0;
  for (auto& e : fs::directory_iterator(dir / "sub")) { (void)e; ++n; }
  EXPECT_EQ(n, 1);
}

TEST(FileTest, MissingFileIsNotFound) {
  auto r = ReadFile("/nonexistent/dir/file.png");
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
}

TEST(NpyTest, RoundTripKeepsShapeDtypeAndValues) {
  TempDir dir;
  auto f = torch::arange(24, torch::kFloat32).view({2, 3, 4}) * 0.5;
  auto i = torch::tensor({-3, 7}, torch::kInt64);
  auto u = torch::tensor({1, 255}, torch::kUInt8);
  for (auto& t : {f, i, u}) {
    ASSERT_TRUE(WriteNpy(dir / "t.npy", t).ok());
    auto back = ReadNpy(dir / "t.npy");
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(back->scalar_type(), t.scalar_type());
    EXPECT_EQ(back->sizes(), t.sizes());
    EXPECT_TRUE(torch::equal(*back, t));
  }
}

TEST(NpyTest, ReadsNumpyWrittenReference) {
  SCAT_REQUIRE_SHARED("data/monodepth2_reference");
  auto K = ReadNpy(testing::SharedDir() + "/data/monodepth2_reference/K.npy");
  ASSERT_TRUE(K.ok()) << K.status();
  ASSERT_EQ(K->sizes(), (std::vector<int64_t>{4, 4}));
  // Monodepth2's normalised KITTI K at 640x192: fx = 0.58·640, fy = 1.92·192.
  EXPECT_NEAR(K->index({0, 0}).item<float>(), 0.58f * 640, 1e-3);
  EXPECT_NEAR(K->index({1, 1}).item<float>(), 1.92f * 192, 1e-3);
  EXPECT_NEAR(K->index({0, 2}).item<float>(), 320.f, 1e-3);
}

TEST(NpyTest, TruncatedDataIsDataLoss) {
  auto bytes = EncodeNpy(torch::ones({10}));
  ASSERT_TRUE(bytes.ok());
  auto r = DecodeNpy(bytes->substr(0, bytes->size() - 4));
  EXPECT_EQ(r.status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(DecodeNpy("garbage").status().code(), StatusCode::kInvalidArgument);
}

cv::Mat Gradient(int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(x % 256, y % 256, (x + y) % 256);
  return m;
}

TEST(ImageTest, PngAndJpegRoundTripWithProbedSize) {
  cv::Mat img = Gradient(123, 45);
  auto png = EncodePng(img);
  ASSERT_TRUE(png.ok());
  auto size = ProbeImageSize(*png);
  ASSERT_TRUE(size.ok());
  EXPECT_EQ(size->width, 123);
  EXPECT_EQ(size->height, 45);
  auto back = DecodeImage(*png);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(cv::norm(*back, img, cv::NORM_INF), 0.0);  // PNG is lossless

  std::vector<unsigned char> jpg;
  cv::imencode(".jpg", img, jpg);
  std::string js(jpg.begin(), jpg.end());
  auto jsize = ProbeImageSize(js);
  ASSERT_TRUE(jsize.ok()) << jsize.status();
  EXPECT_EQ(jsize->width, 123);
  EXPECT_EQ(jsize->height, 45);
}

// Only what the header probe reads as PNG or JPEG reaches a decoder: a valid BMP and TIFF, a
// PNM whose header declares 100000 x 100000 pixels, and the 199-byte malformed JPEG that took
// 2.16 GB through OpenCV's libjpeg (fuzz/known/, libFuzzer 2026-12-24) are refused at once.
TEST(FileTest, AtomicWriteTemporariesAreRecognised) {
  EXPECT_TRUE(IsAtomicWriteTemporary("last.ckpt.tmp.4242.0"));
  EXPECT_FALSE(IsAtomicWriteTemporary("last.ckpt"));
  EXPECT_FALSE(IsAtomicWriteTemporary("config.yaml"));
}

TEST(ImageTest, OnlyPngAndJpegAreDecoded) {
  std::vector<uchar> bmp, tiff;
  ASSERT_TRUE(cv::imencode(".bmp", cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)), bmp));
  ASSERT_TRUE(cv::imencode(".tiff", cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)), tiff));
  const std::string pnm = "P5\n100000 100000\n255\n" + std::string(64, '\0');
  std::vector<std::string> inputs = {std::string(bmp.begin(), bmp.end()), std::string(tiff.begin(), tiff.end()), pnm};
  // ctest runs the tests in the source root.
  if (auto oom = ReadFile("fuzz/known/image_decode_oom_before_fix.bin"); oom.ok()) {
    inputs.push_back(*oom);
  } else {
    ADD_FAILURE() << oom.status();
  }
  for (const std::string& bytes : inputs) {
    auto d = DecodeImage(bytes);
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.status().code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(d.status().message(), "cannot decode image: unknown or malformed format");
  }
  EXPECT_TRUE(DecodeImage(*EncodePng(Gradient(16, 16))).ok());
}

TEST(ImageTest, BadInputsGetSpecificErrors) {
  EXPECT_EQ(DecodeImage("").status().code(), StatusCode::kInvalidArgument);
  auto garbage = DecodeImage("this is not an image at all");
  EXPECT_EQ(garbage.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(garbage.status().message().find("malformed"), std::string::npos) << garbage.status();
  auto png = *EncodePng(Gradient(64, 64));
  auto truncated = DecodeImage(png.substr(0, png.size() / 3));
  EXPECT_EQ(truncated.status().code(), StatusCode::kInvalidArgument);
  ImageLimits small;
  small.max_pixels = 1000;
  auto big = DecodeImage(png, small);
  EXPECT_EQ(big.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(big.status().message().find("64x64"), std::string::npos);
}

TEST(ImageTest, ImageExtensions) {
  EXPECT_TRUE(HasImageExtension("dir/0000000000.png"));
  EXPECT_TRUE(HasImageExtension("A.JPEG"));
  EXPECT_FALSE(HasImageExtension("x.tiff"));  // DecodeImage refuses TIFF and BMP, so
  EXPECT_FALSE(HasImageExtension("x.bmp"));   // folder listings skip them
  EXPECT_TRUE(HasImageExtension("x.Jpg"));
  EXPECT_FALSE(HasImageExtension("calib_cam_to_cam.txt"));
  EXPECT_FALSE(HasImageExtension("png"));
}

TEST(DepthPngTest, KittiConventionRoundTrip) {
  TempDir dir;
  cv::Mat d(2, 3, CV_32FC1);
  d.at<float>(0, 0) = 1.0f;
  d.at<float>(0, 1) = 12.3456f;
  d.at<float>(0, 2) = 0.0f;  // invalid
  d.at<float>(1, 0) = std::numeric_limits<float>::quiet_NaN();
  d.at<float>(1, 1) = 300.0f;  // clamped to 65535/256
  d.at<float>(1, 2) = 80.0f;
  ASSERT_TRUE(WriteDepthPng(dir / "d.png", d).ok());
  cv::Mat raw = cv::imread(dir / "d.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(raw.at<uint16_t>(0, 0), 256);
  EXPECT_EQ(raw.at<uint16_t>(0, 1), 3160);  // round(12.3456·256)
  EXPECT_EQ(raw.at<uint16_t>(0, 2), 0);
  EXPECT_EQ(raw.at<uint16_t>(1, 0), 0);
  EXPECT_EQ(raw.at<uint16_t>(1, 1), 65535);
  auto back = ReadDepthPng(dir / "d.png");
  ASSERT_TRUE(back.ok());
  EXPECT_FLOAT_EQ(back->at<float>(1, 2), 80.0f);
  EXPECT_NEAR(back->at<float>(0, 1), 12.3456f, 0.5 / 256);
  EXPECT_EQ(ReadDepthPng(dir / "missing.png").status().code(), StatusCode::kNotFound);
}

TEST(ColormapTest, HigherDisparityIsBrighter) {
  cv::Mat disp(10, 100, CV_32FC1);
  for (int x = 0; x < 100; ++x) disp.col(x).setTo(x / 100.0f);
  auto c = ColorizeDisparity(disp);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c->type(), CV_8UC3);
  ASSERT_EQ(c->size(), disp.size());
  auto lum = [&](int x) { auto v = c->at<cv::Vec3b>(5, x); return v[0] + v[1] + v[2]; };
  EXPECT_LT(lum(0), 30);    // magma starts near black
  EXPECT_GT(lum(99), 500);  // and ends near white-yellow
  EXPECT_LT(lum(20), lum(60));
  EXPECT_EQ(ColorizeDisparity(cv::Mat()).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace scat
