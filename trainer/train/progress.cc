#include "trainer/train/progress.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/io/file.h"
#include "core/io/image.h"

namespace scat::train {

nlohmann::json StepRecord::ToJson() const {
  nlohmann::json j = {{"step", step},
                      {"epoch", epoch},
                      {"loss", loss},
                      {"lr", lr},
                      {"images_per_s", images_per_s},
                      {"data_wait_share", data_wait_share},
                      {"time_forward_s", forward_s},
                      {"time_backward_s", backward_s},
                      {"time_optimizer_s", optimizer_s},
                      {"time_data_s", data_s}};
  for (const auto& [k, v] : extra.items()) j[k] = v;
  return j;
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const int64_t s = static_cast<int64_t>(std::llround(seconds));
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", static_cast<long long>(s / 3600), static_cast<long long>(s % 3600 / 60));
  } else if (s >= 60) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", static_cast<long long>(s / 60), static_cast<long long>(s % 60));
  } else {
    std::snprintf(buf, sizeof buf, "%llds", static_cast<long long>(s));
  }
  return buf;
}

std::string ProgressLine(const StepRecord& r, int64_t total_steps, double eta_seconds) {
  constexpr int kWidth = 20;
  const double frac = total_steps > 0 ? std::clamp(static_cast<double>(r.step) / total_steps, 0.0, 1.0) : 0.0;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar = "[" + std::string(filled, '#') + std::string(kWidth - filled, '.') + "]";
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s step %lld/%lld ep %lld loss %.4f %.2f img/s data %.0f%% ETA %s", bar.c_str(),
                static_cast<long long>(r.step), static_cast<long long>(total_steps), static_cast<long long>(r.epoch),
                r.loss, r.images_per_s, 100.0 * r.data_wait_share, FormatDuration(eta_seconds).c_str());
  return buf;
}

StatusOr<std::vector<nlohmann::json>> ReadJsonl(const std::string& path) {
  ASSIGN_OR_RETURN(auto text, ReadFile(path));
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    auto j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!j.is_discarded()) out.push_back(std::move(j));
  }
  return out;
}

StatusOr<JsonlLog> JsonlLog::Open(const std::string& path, int64_t keep_up_to_step) {
  if (keep_up_to_step >= 0) {
    auto records = ReadJsonl(path);
    std::string kept;
    if (records.ok()) {
      for (const auto& r : *records) {
        if (r.value("step", int64_t{0}) <= keep_up_to_step) kept += r.dump() + "\n";
      }
    }
    RETURN_IF_ERROR(WriteFileAtomic(path, kept));
  }
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (f == nullptr) return InternalError("cannot open " + path + " for appending");
  return JsonlLog(f);
}

JsonlLog::JsonlLog(JsonlLog&& o) noexcept : f_(o.f_) { o.f_ = nullptr; }
JsonlLog& JsonlLog::operator=(JsonlLog&& o) noexcept {
  if (this != &o) {
    if (f_) std::fclose(f_);
    f_ = o.f_;
    o.f_ = nullptr;
  }
  return *this;
}
JsonlLog::~JsonlLog() {
  if (f_) std::fclose(f_);
}

Status JsonlLog::Append(const nlohmann::json& record) {
  const std::string line = record.dump() + "\n";
  if (std::fwrite(line.data(), 1, line.size(), f_) != line.size() || std::fflush(f_) != 0) {
    return InternalError("cannot append to the training log");
  }
  return Status::Ok();
}

Status WriteLossPlot(const std::string& png_path, const std::vector<nlohmann::json>& records, const std::string& title) {
  std::vector<cv::Point2d> loss;
  std::vector<std::pair<std::string, std::vector<cv::Point2d>>> val;  // val_<metric> series
  for (const auto& r : records) {
    if (!r.contains("step")) continue;
    const double step = r["step"].get<double>();
    if (r.contains("loss") && r["loss"].is_number()) loss.emplace_back(step, r["loss"].get<double>());
    for (const auto& [k, v] : r.items()) {
      if (k.rfind("val_", 0) != 0 || !v.is_number()) continue;
      auto it = std::find_if(val.begin(), val.end(), [&](const auto& s) { return s.first == k; });
      if (it == val.end()) it = val.insert(val.end(), {k, {}});
      it->second.emplace_back(step, v.get<double>());
    }
  }
  if (loss.empty()) return InvalidArgumentError("no step records to plot");

  const int W = 900, H = 480, left = 70, right = 20, top = 40, bottom = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = loss.front().x, x1 = loss.back().x, y0 = loss[0].y, y1 = loss[0].y;
  for (const auto& p : loss) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) y1 = y0 + 1e-6;
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  auto map = [&](const cv::Point2d& p, double lo, double hi) {
    return cv::Point(static_cast<int>(left + (p.x - x0) / (x1 - x0) * (W - left - right)),
                     static_cast<int>(H - bottom - (p.y - lo) / (hi - lo) * (H - top - bottom)));
  };
  const cv::Scalar axis(60, 60, 60);
  cv::rectangle(img, cv::Point(left, top), cv::Point(W - right, H - bottom), axis, 1);
  for (int i = 0; i <= 4; ++i) {
    const double y = y0 + (y1 - y0) * i / 4;
    const int py = map({x0, y}, y0, y1).y;
    cv::line(img, cv::Point(left, py), cv::Point(W - right, py), cv::Scalar(225, 225, 225), 1);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", y);
    cv::putText(img, buf, cv::Point(4, py + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, axis, 1, cv::LINE_AA);
  }
  for (int i = 0; i <= 4; ++i) {
    const double x = x0 + (x1 - x0) * i / 4;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", x);
    cv::putText(img, buf, cv::Point(map({x, y0}, y0, y1).x - 10, H - bottom + 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, axis, 1,
                cv::LINE_AA);
  }
  cv::putText(img, "step", cv::Point(W / 2 - 15, H - 12), cv::FONT_HERSHEY_SIMPLEX, 0.5, axis, 1, cv::LINE_AA);
  cv::putText(img, title, cv::Point(left, 26), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::vector<cv::Point> pts;
  for (const auto& p : loss) pts.push_back(map(p, y0, y1));
  cv::polylines(img, pts, false, cv::Scalar(180, 90, 30), 2, cv::LINE_AA);
  // Validation series on their own vertical range (right-hand labels), as markers.
  const cv::Scalar colours[] = {cv::Scalar(40, 40, 200), cv::Scalar(40, 160, 40), cv::Scalar(160, 40, 160)};
  int legend_y = top + 18;
  cv::putText(img, "loss", cv::Point(W - right - 170, legend_y), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(180, 90, 30), 1,
              cv::LINE_AA);
  for (size_t i = 0; i < val.size() && i < 3; ++i) {
    double lo = val[i].second[0].y, hi = lo;
    for (const auto& p : val[i].second) {
      lo = std::min(lo, p.y);
      hi = std::max(hi, p.y);
    }
    if (hi <= lo) hi = lo + 1e-6;
    std::vector<cv::Point> vp;
    for (const auto& p : val[i].second) {
      vp.push_back(map(p, lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)));
      cv::circle(img, vp.back(), 4, colours[i], cv::FILLED, cv::LINE_AA);
    }
    if (vp.size() > 1) cv::polylines(img, vp, false, colours[i], 1, cv::LINE_AA);
    legend_y += 18;
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s (%.3f..%.3f)", val[i].first.c_str(), lo, hi);
    cv::putText(img, buf, cv::Point(W - right - 170, legend_y), cv::FONT_HERSHEY_SIMPLEX, 0.45, colours[i], 1, cv::LINE_AA);
  }
  return WritePng(png_path, img);
}

}  // namespace scat::train
