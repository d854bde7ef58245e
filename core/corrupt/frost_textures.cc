// Frost texture loading and procedural generation; see frost_textures.h.
#include "core/corrupt/frost_textures.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <random>

#include "core/io/image.h"

namespace scat::corrupt {

StatusOr<std::shared_ptr<const FrostTextures>> FrostTextures::Load(const std::string& dir) {
  static const char* kNames[6] = {"frost1.png", "frost2.png", "frost3.png",
                                  "frost4.jpg", "frost5.jpg", "frost6.jpg"};
  if (!std::filesystem::is_directory(dir)) return NotFoundError("frost texture folder not found: " + dir);
  std::vector<cv::Mat> t;
  for (const char* n : kNames) {
    auto img = ReadImage(dir + "/" + n);
    if (!img.ok()) return img.status().WithContext("frost texture " + std::string(n));
    t.push_back(std::move(*img));
  }
  return std::shared_ptr<const FrostTextures>(new FrostTextures(std::move(t), "official:" + dir));
}

namespace {

// One texture: a frosty haze (multi-octave value noise) plus many branching thin bright
// crystal needles, bluish white, on a dark background (the official ones look like that).
cv::Mat MakeTexture(int width, int height, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  cv::Mat haze(height, width, CV_32F, cv::Scalar(0));
  for (int octave = 0; octave < 5; ++octave) {
    const int cells = 4 << octave;
    cv::Mat small(cells * height / width + 2, cells + 2, CV_32F);
    for (int y = 0; y < small.rows; ++y)
      for (int x = 0; x < small.cols; ++x) small.at<float>(y, x) = u(rng);
    cv::Mat big;
    cv::resize(small, big, haze.size(), 0, 0, cv::INTER_CUBIC);
    haze += big * (0.5f / float(1 << octave));
  }
  cv::normalize(haze, haze, 0, 1, cv::NORM_MINMAX);
  cv::pow(haze, 2.0, haze);
  cv::Mat needles(height, width, CV_32F, cv::Scalar(0));
  const int n = width * height / 900;
  for (int i = 0; i < n; ++i) {
    cv::Point2f p(u(rng) * width, u(rng) * height);
    float angle = u(rng) * 6.2831853f;
    float len = 5.f + 40.f * u(rng) * u(rng);
    const float bright = 0.3f + 0.7f * u(rng);
    for (int seg = 0; seg < 4; ++seg) {
      cv::Point2f q = p + cv::Point2f(std::cos(angle), std::sin(angle)) * len;
      cv::line(needles, p, q, cv::Scalar(bright), 1, cv::LINE_AA);
      const float side = angle + (u(rng) < 0.5f ? 1.0f : -1.0f);  // a branch at ~57 degrees
      cv::line(needles, (p + q) * 0.5f,
               (p + q) * 0.5f + cv::Point2f(std::cos(side), std::sin(side)) * len * 0.5f,
               cv::Scalar(bright * 0.8f), 1, cv::LINE_AA);
      p = q;
      angle += (u(rng) - 0.5f) * 0.8f;
      len *= 0.8f;
    }
  }
  cv::GaussianBlur(needles, needles, cv::Size(3, 3), 0.6);
  cv::Mat v = cv::min(haze * 0.55f + needles * 0.8f, 1.0f);
  cv::Mat bgr(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float a = v.at<float>(y, x);
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(255.f * a),
                                          cv::saturate_cast<uint8_t>(240.f * a),
                                          cv::saturate_cast<uint8_t>(225.f * a));
    }
  return bgr;
}

}  // namespace

std::shared_ptr<const FrostTextures> FrostTextures::Procedural() {
  static const std::shared_ptr<const FrostTextures> kSet = [] {
    const int sizes[6][2] = {{800, 534}, {720, 480}, {640, 426}, {527, 350}, {600, 400}, {700, 466}};
    std::vector<cv::Mat> t;
    for (int i = 0; i < 6; ++i) t.push_back(MakeTexture(sizes[i][0], sizes[i][1], 1000 + i));
    return std::shared_ptr<const FrostTextures>(new FrostTextures(std::move(t), "procedural"));
  }();
  return kSet;
}

}  // namespace scat::corrupt
