// Depth statistics: min, max, mean and the exact median (the rank-n/2 element a full
// nth_element would pick) on random, skewed, constant, two-valued and non-continuous maps;
// bad maps refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "core/estimator/depth_stats.h"

namespace scat {
namespace {

float ReferenceMedian(const cv::Mat& m) {
  std::vector<float> v;
  for (int r = 0; r < m.rows; ++r) v.insert(v.end(), m.ptr<float>(r), m.ptr<float>(r) + m.cols);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(DepthStatsTest, ExactMedianAndMomentsOnManyMaps) {
  std::mt19937 rng(5);
  std::vector<cv::Mat> maps;
  for (int i = 0; i < 20; ++i) {
    cv::Mat m(37 + i, 91 + 3 * i, CV_32FC1);
    std::lognormal_distribution<float> skewed(2.0f, 1.0f);  // most depths near, a long far tail
    for (int r = 0; r < m.rows; ++r)
      for (int c = 0; c < m.cols; ++c) m.at<float>(r, c) = i % 2 ? skewed(rng) : std::uniform_real_distribution<float>(0.1f, 80)(rng);
    maps.push_back(m);
  }
  cv::Mat two(10, 11, CV_32FC1, cv::Scalar(3.0f));
  two.rowRange(0, 6).setTo(90.0f);  // 66 of 110 at 90: the median is 90
  maps.push_back(two);
  cv::Mat big(192, 640, CV_32FC1);
  cv::randu(big, 0.5, 100);
  maps.push_back(big(cv::Rect(13, 7, 301, 99)));  // not continuous
  for (const auto& m : maps) {
    auto s = ComputeDepthStats(m);
    ASSERT_TRUE(s.ok()) << s.status();
    double lo, hi;
    cv::minMaxLoc(m, &lo, &hi);
    EXPECT_EQ(s->min, static_cast<float>(lo));
    EXPECT_EQ(s->max, static_cast<float>(hi));
    EXPECT_FLOAT_EQ(s->mean, static_cast<float>(cv::mean(m)[0]));
    EXPECT_EQ(s->median, ReferenceMedian(m)) << m.rows << "x" << m.cols;
  }
  EXPECT_EQ(ComputeDepthStats(two)->median, 90.0f);
  cv::Mat flat(4, 4, CV_32FC1, cv::Scalar(7.5f));
  auto f = ComputeDepthStats(flat);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->median, 7.5f);
  EXPECT_EQ(f->min, 7.5f);
}

TEST(DepthStatsTest, BadMapsAreRefused) {
  EXPECT_EQ(ComputeDepthStats(cv::Mat()).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeDepthStats(cv::Mat(4, 4, CV_8UC1, cv::Scalar(1))).status().code(), StatusCode::kInvalidArgument);
  cv::Mat nan(4, 4, CV_32FC1, cv::Scalar(1.0f));
  nan.at<float>(2, 2) = std::nanf("");
  auto s = ComputeDepthStats(nan);
  EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("non-finite"), std::string::npos) << s.status();
}

}  // namespace
}  // namespace scat
