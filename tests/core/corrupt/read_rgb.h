// Test helper of the corruption suites: read an image file as 8-bit RGB (the corruptions'
// channel order), failing the current test when it cannot be read.
#pragma once

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <string>

#include "core/io/image.h"

namespace scat::testing {

inline cv::Mat ReadRgb(const std::string& path) {
  auto m = ReadImage(path);
  EXPECT_TRUE(m.ok()) << m.status();
  if (!m.ok()) return {};
  cv::Mat rgb;
  cv::cvtColor(*m, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

}  // namespace scat::testing
