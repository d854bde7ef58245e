// Photo textures (core/synth/photo_texture.h): seamless tiles of the requested brightness,
// swapped into a drive's materials without moving any depth, refused when misconfigured.
#include "core/synth/photo_texture.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "core/synth/renderer.h"

namespace scat::synth {
namespace {
namespace fs = std::filesystem;

// Two photographs (a colour gradient with stripes, and noise) in a fresh folder, one in a
// subfolder: listing is recursive.
std::string PhotoDir() {
  const fs::path dir = fs::temp_directory_path() / ("scat_photo_test_" + std::to_string(::getpid()));
  fs::create_directories(dir / "sub");
  cv::Mat a(120, 200, CV_8UC3), b(90, 90, CV_8UC3);
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) a.at<cv::Vec3b>(y, x) = cv::Vec3b(x % 40 < 20 ? 30 : 200, y * 2, x);
  cv::randu(b, 0, 255);
  EXPECT_TRUE(cv::imwrite((dir / "a.png").string(), a));
  EXPECT_TRUE(cv::imwrite((dir / "sub" / "b.jpg").string(), b));
  std::FILE* f = std::fopen((dir / "notes.txt").string().c_str(), "w");  // not a photograph: ignored
  std::fclose(f);
  return dir.string();
}

TEST(PhotoTextureTest, TilesAreSeamlessAndAsBrightAsAsked) {
  const std::string dir = PhotoDir();
  auto paths = ListPhotos(dir);
  ASSERT_TRUE(paths.ok()) << paths.status();
  ASSERT_EQ(paths->size(), 2u);
  EXPECT_EQ(fs::path((*paths)[1]).filename(), "b.jpg");
  PhotoTextureOptions o;
  o.crops_per_image = 3;
  o.crop_px = 32;
  o.texel_m = 0.1f;  // a 6.4 m tile
  auto tiles = MakePhotoTextures(*paths, o, 7);
  ASSERT_TRUE(tiles.ok()) << tiles.status();
  ASSERT_EQ(tiles->size(), 6u);
  for (const Texture& t : *tiles) {
    // Mirrored: the texel at u and at (tile - u) are the same, so the tile wraps without a seam.
    for (float u : {0.05f, 0.75f, 2.15f}) {
      const Vec3 l = t.Sample(u, 1.05f, 0), r = t.Sample(6.4f - u, 1.05f, 0);
      EXPECT_NEAR(l.x, r.x, 2e-3);
      EXPECT_NEAR(l.y, r.y, 2e-3);
      EXPECT_NEAR(l.z, r.z, 2e-3);
    }
    // The coarsest level is the tile's mean: luminance 0.25 (less where bright texels clip).
    const Vec3 mean = t.Sample(0, 0, 100);
    const float lum = 0.2126f * mean.x + 0.7152f * mean.y + 0.0722f * mean.z;
    EXPECT_GT(lum, 0.20f);
    EXPECT_LT(lum, 0.26f);
  }
  // Deterministic for a seed, different for another.
  auto again = MakePhotoTextures(*paths, o, 7), other = MakePhotoTextures(*paths, o, 8);
  EXPECT_EQ((*again)[4].Sample(1.3f, 2.1f, 0).x, (*tiles)[4].Sample(1.3f, 2.1f, 0).x);
  EXPECT_NE((*other)[4].Sample(1.3f, 2.1f, 0).x, (*tiles)[4].Sample(1.3f, 2.1f, 0).x);
  fs::remove_all(dir);
}

TEST(PhotoTextureTest, PhotoMaterialsChangePixelsNeverDepth) {
  const std::string dir = PhotoDir();
  PhotoTextureOptions po;
  po.crop_px = 32;
  auto tiles = MakePhotoTextures(ListPhotos(dir).value(), po, 1);
  ASSERT_TRUE(tiles.ok()) << tiles.status();
  SceneOptions plain = RoadPreset(SceneOptions{});
  plain.width = 160;
  plain.height = 64;
  plain.frames = 6;
  plain.lookahead_m = 150;
  SceneOptions photo = plain;
  photo.photo_textures = std::make_shared<const std::vector<Texture>>(std::move(*tiles));
  photo.photo_texture_prob = 1;  // every material swapped
  for (uint64_t seed : {3, 4}) {
    const Scene a = GenerateScene(plain, seed).value(), b = GenerateScene(photo, seed).value();
    ASSERT_NE(b.vehicle_photo, nullptr);
    ASSERT_EQ(a.vehicle_photo, nullptr);
    EXPECT_NE(b.asphalt, a.asphalt);
    EXPECT_EQ(a.objects.size(), b.objects.size());
    const RenderedFrame fa = Renderer(&a).Render(3), fb = Renderer(&b).Render(3);
    EXPECT_EQ(cv::norm(fa.depth, fb.depth, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(fa.label, fb.label, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::norm(fa.bgr, fb.bgr, cv::NORM_L1) / fa.bgr.total(), 5.0);
  }
  fs::remove_all(dir);
}

TEST(PhotoTextureTest, BadInputsAreRefusedWithTheirCause) {
  EXPECT_EQ(ListPhotos("/nonexistent/photos").status().code(), StatusCode::kNotFound);
  const fs::path empty = fs::temp_directory_path() / ("scat_photo_empty_" + std::to_string(::getpid()));
  fs::create_directories(empty);
  auto none = ListPhotos(empty.string());
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(none.status().message(), "no .png or .jpg photographs under " + empty.string());
  const std::string broken = (empty / "broken.png").string();
  std::FILE* f = std::fopen(broken.c_str(), "w");
  std::fputs("not a png", f);
  std::fclose(f);
  auto bad = MakePhotoTextures({broken}, {}, 1);
  EXPECT_EQ(bad.status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(bad.status().message(), "photo texture " + broken + ": cannot decode image: unknown or malformed format");
  PhotoTextureOptions o;
  o.crop_px = 48;  // not a power of two
  EXPECT_EQ(MakePhotoTextures({broken}, o, 1).status().code(), StatusCode::kInvalidArgument);
  SceneOptions s;
  s.photo_texture_prob = 0.5f;  // without tiles
  auto scene = GenerateScene(s, 1);
  EXPECT_EQ(scene.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(scene.status().message(), "photo_texture_prob > 0 needs photo textures");
  fs::remove_all(empty);
}

}  // namespace
}  // namespace scat::synth
