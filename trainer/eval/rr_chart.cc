// RR bar chart; see rr_chart.h.
#include "trainer/eval/rr_chart.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/corrupt/corruption.h"
#include "core/io/image.h"

namespace scat::eval {
namespace {

const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225), kWhite(255, 255, 255);

cv::Scalar GroupColour(const std::string& corruption) {
  auto info = corrupt::FindCorruption(corruption);
  if (!info.ok()) return cv::Scalar(150, 150, 150);
  switch (info->group) {  // BGR
    case corrupt::CorruptionGroup::kWeatherLighting: return cv::Scalar(196, 132, 52);
    case corrupt::CorruptionGroup::kSensorMovement: return cv::Scalar(58, 160, 240);
    case corrupt::CorruptionGroup::kDataProcessing: return cv::Scalar(84, 170, 84);
  }
  return cv::Scalar(150, 150, 150);
}

std::string Percent(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Text written upwards (rotated 90 degrees counter-clockwise), its top end at `anchor`.
void PutVerticalText(cv::Mat& img, const std::string& text, cv::Point anchor, double scale) {
  int base = 0;
  const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  cv::Mat strip(ts.height + base + 4, ts.width + 4, CV_8UC3, kWhite);
  cv::putText(strip, text, {2, ts.height + 2}, cv::FONT_HERSHEY_SIMPLEX, scale, kInk, 1, cv::LINE_AA);
  cv::Mat up;
  cv::rotate(strip, up, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect r(anchor.x - up.cols / 2, anchor.y, up.cols, up.rows);
  r &= cv::Rect(0, 0, img.cols, img.rows);
  if (r.area() > 0) up(cv::Rect(0, 0, r.width, r.height)).copyTo(img(r));
}

}  // namespace

StatusOr<cv::Mat> DrawRrChart(const metrics::RobustnessSummary& s, const RrChartOptions& o) {
  if (s.corruptions.empty()) return InvalidArgumentError("no corruptions to chart");
  if (o.width < 200 || o.height < 200) return InvalidArgumentError("chart must be at least 200 x 200 pixels");
  try {
    cv::Mat img(o.height, o.width, CV_8UC3, kWhite);
    // Room below the axis for the longest name, written upwards.
    int longest = 0;
    for (const auto& c : s.corruptions)
      longest = std::max(longest, cv::getTextSize(c.corruption, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, nullptr).width);
    const int left = 60, right = 20, top = 50, bottom = std::min(o.height / 2, longest + 20);
    const int pw = o.width - left - right, ph = o.height - top - bottom;
    double top_value = 100;
    for (const auto& c : s.corruptions) top_value = std::max(top_value, 100 * c.rr);
    top_value = std::ceil(top_value / 20 + 0.25) * 20;  // headroom for the value labels
    auto y_of = [&](double v) { return top + int(std::lround(ph * (1 - std::clamp(v, 0.0, top_value) / top_value))); };

    cv::putText(img, o.title, {left, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.7, kInk, 1, cv::LINE_AA);
    for (double g = 0; g <= top_value + 1e-9; g += 20) {
      const int y = y_of(g);
      cv::line(img, {left, y}, {left + pw, y}, kGrid, 1);
      cv::putText(img, Percent(g, 0), {8, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kInk, 1, cv::LINE_AA);
    }
    const int n = int(s.corruptions.size());
    const double slot = double(pw) / n;
    const int bar = std::clamp(int(slot * 0.7), 1, 60);
    for (int i = 0; i < n; ++i) {
      const auto& c = s.corruptions[i];
      const int cx = left + int(slot * (i + 0.5));
      const int y = y_of(100 * c.rr);
      cv::rectangle(img, cv::Point(cx - bar / 2, y), cv::Point(cx - bar / 2 + bar - 1, top + ph),
                    GroupColour(c.corruption), cv::FILLED);
      const std::string v = Percent(100 * c.rr, 1);
      const cv::Size ts = cv::getTextSize(v, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, nullptr);
      cv::putText(img, v, {cx - ts.width / 2, y - 5}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kInk, 1, cv::LINE_AA);
      PutVerticalText(img, c.corruption, {cx, top + ph + 6}, 0.45);
    }
    // mRR, dashed.
    const int ym = y_of(s.mrr);
    for (int x = left; x < left + pw; x += 12) cv::line(img, {x, ym}, {std::min(x + 6, left + pw), ym}, kInk, 1);
    // Its label in the title row, clear of the bar values.
    const std::string mrr = "- - mRR " + Percent(s.mrr, 2) + " %";
    const int mw = cv::getTextSize(mrr, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, nullptr).width;
    cv::putText(img, mrr, {left + pw - mw, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kInk, 1, cv::LINE_AA);
    cv::line(img, {left, top}, {left, top + ph}, kInk, 1);
    cv::line(img, {left, top + ph}, {left + pw, top + ph}, kInk, 1);
    cv::putText(img, "RR %", {8, top - 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kInk, 1, cv::LINE_AA);
    return img;
  } catch (const cv::Exception& e) {
    return InternalError(std::string("drawing the RR chart: ") + e.what());
  }
}

Status WriteRrChart(const std::string& path, const metrics::RobustnessSummary& s, const RrChartOptions& o) {
  ASSIGN_OR_RETURN(cv::Mat img, DrawRrChart(s, o));
  return WritePng(path, img);
}

}  // namespace scat::eval
