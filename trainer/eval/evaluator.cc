// The Eigen-protocol evaluation loop; see evaluator.h.
#include "trainer/eval/evaluator.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "core/io/image.h"
#include "core/kitti/layout.h"

namespace scat::eval {
namespace {

// Runs fn(i) for i in [0, n) on up to `threads` threads; returns the first error by index.
Status ParallelFor(int n, int threads, const std::function<Status(int)>& fn) {
  if (threads <= 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, n);
  std::vector<Status> status(n);
  std::atomic<int> next{0};
  auto work = [&] {
    for (int i; (i = next.fetch_add(1)) < n;) status[i] = fn(i);
  };
  if (threads <= 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work);
    for (auto& t : pool) t.join();
  }
  for (const Status& s : status) RETURN_IF_ERROR(s);
  return Status::Ok();
}

std::string Fixed3(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

}  // namespace

ScaleStats SummariseScales(const std::vector<double>& scales) {
  ScaleStats st;
  if (scales.empty()) return st;
  double sum = 0, sq = 0;
  st.min = st.max = scales.front();
  for (double v : scales) {
    sum += v, sq += v * v;
    st.min = std::min(st.min, v), st.max = std::max(st.max, v);
  }
  const double n = static_cast<double>(scales.size());
  st.mean = sum / n;
  st.stddev = std::sqrt(std::max(0.0, sq / n - st.mean * st.mean));
  st.cv = st.mean != 0 ? st.stddev / st.mean : 0;
  return st;
}

nlohmann::json ErrorsToJson(const metrics::DepthErrors& e) {
  return {{"abs_rel", e.abs_rel}, {"sq_rel", e.sq_rel}, {"rmse", e.rmse}, {"rmse_log", e.rmse_log},
          {"a1", e.a1},           {"a2", e.a2},         {"a3", e.a3}};
}

StatusOr<metrics::DepthErrors> ErrorsFromJson(const nlohmann::json& j) {
  metrics::DepthErrors e;
  const std::pair<const char*, double*> fields[] = {{"abs_rel", &e.abs_rel}, {"sq_rel", &e.sq_rel},
                                                    {"rmse", &e.rmse},       {"rmse_log", &e.rmse_log},
                                                    {"a1", &e.a1},           {"a2", &e.a2},
                                                    {"a3", &e.a3}};
  for (const auto& [key, dst] : fields) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_number())
      return InvalidArgumentError(std::string("depth errors need a number '") + key + "'");
    *dst = j[key].get<double>();
  }
  return e;
}

std::string ErrorsMarkdownTable(const std::vector<std::pair<std::string, metrics::DepthErrors>>& rows) {
  std::string s = "| | abs_rel ↓ | sq_rel ↓ | rmse ↓ | rmse_log ↓ | δ<1.25 ↑ | δ<1.25² ↑ | δ<1.25³ ↑ |\n"
                  "|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, e] : rows) {
    s += "| " + name;
    for (double v : {e.abs_rel, e.sq_rel, e.rmse, e.rmse_log, e.a1, e.a2, e.a3}) s += " | " + Fixed3(v);
    s += " |\n";
  }
  return s;
}

nlohmann::json EvaluationResult::ToJson() const { return ErrorsToJson(mean); }

nlohmann::json EvaluationResult::RangesToJson() const {
  nlohmann::json j;
  if (near_images > 0) {
    j["near"] = ErrorsToJson(near_mean);
    j["near"]["max_depth_m"] = near_max_depth;
    j["near"]["images"] = near_images;
  }
  j["scale"] = {{"mean", scale.mean}, {"std", scale.stddev}, {"min", scale.min}, {"max", scale.max}, {"cv", scale.cv}};
  return j;
}

std::string EvaluationResult::ToMarkdown(const std::string& name) const {
  std::vector<std::pair<std::string, metrics::DepthErrors>> rows = {{name, mean}};
  if (near_images > 0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, ", gt < %g m", near_max_depth);
    rows.push_back({name + buf, near_mean});
  }
  return ErrorsMarkdownTable(rows);
}

DisparityFn EstimatorDisparity(const DepthEstimator& estimator) {
  return [&estimator](const std::vector<cv::Mat>& images) -> StatusOr<std::vector<cv::Mat>> {
    ASSIGN_OR_RETURN(std::vector<DepthResult> results, estimator.EstimateBatch(images, PixelOrder::kBgr));
    std::vector<cv::Mat> disp;
    disp.reserve(results.size());
    for (const DepthResult& r : results) {
      cv::Mat d;
      cv::divide(1.0, r.depth, d, CV_32F);  // the checkpoint's range and depth_scale included
      disp.push_back(d);
    }
    return disp;
  };
}

DisparityFn ConstantDisparity() {
  return [](const std::vector<cv::Mat>& images) -> StatusOr<std::vector<cv::Mat>> {
    // 1x1 is enough: EvaluateDisparity resizes it to the ground truth's size.
    return std::vector<cv::Mat>(images.size(), cv::Mat(1, 1, CV_32F, cv::Scalar(1.0)));
  };
}

ImageFn RawImages(const std::string& data_root) {
  return [data_root](const kitti::SplitEntry& e) -> StatusOr<cv::Mat> {
    const std::string path = kitti::ImagePath(data_root, e.folder, e.frame, e.side);
    auto img = ReadImage(path);
    if (!img.ok() && img.status().code() == StatusCode::kNotFound) return NotFoundError("image not found: " + path);
    return img;
  };
}

std::vector<kitti::SplitEntry> SelectEntries(const std::vector<kitti::SplitEntry>& entries, int max_images) {
  const size_t n = entries.size();
  if (max_images <= 0 || size_t(max_images) >= n) return entries;
  std::vector<kitti::SplitEntry> out;
  for (size_t i = 0; i < size_t(max_images); ++i) out.push_back(entries[i * n / size_t(max_images)]);
  return out;
}

StatusOr<EvaluationResult> EvaluateWith(const DisparityFn& predict, const ImageFn& images,
                                        const std::string& data_root,
                                        const std::vector<kitti::SplitEntry>& all_entries,
                                        const EvaluationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (all_entries.empty()) return InvalidArgumentError("the split has no entries to evaluate");
  if (options.batch_size < 1) return InvalidArgumentError("batch size must be at least 1");
  const std::vector<kitti::SplitEntry> entries = SelectEntries(all_entries, options.max_images);
  const int total = int(entries.size());
  EvaluationResult result;
  result.per_image.reserve(entries.size());
  for (int b0 = 0; b0 < total; b0 += options.batch_size) {
    const int n = std::min(options.batch_size, total - b0);
    std::vector<cv::Mat> imgs(n), gts(n);
    RETURN_IF_ERROR(ParallelFor(n, options.threads, [&](int i) -> Status {
      const kitti::SplitEntry& e = entries[b0 + i];
      ASSIGN_OR_RETURN(imgs[i], images(e));
      ASSIGN_OR_RETURN(gts[i], LoadGroundTruth(data_root, e, options.gt));
      return Status::Ok();
    }));
    ASSIGN_OR_RETURN(std::vector<cv::Mat> disp, predict(imgs));
    if (int(disp.size()) != n)
      return InvalidArgumentError("the predictor returned " + std::to_string(disp.size()) + " disparity maps for " +
                                  std::to_string(n) + " images");
    std::vector<metrics::ImageDepthErrors> errs(n);
    RETURN_IF_ERROR(ParallelFor(n, options.threads, [&](int i) -> Status {
      auto e = metrics::EvaluateDisparityRanges(gts[i], disp[i], options.eigen);
      if (!e.ok()) return e.status().WithContext(EntryName(entries[b0 + i]));
      errs[i] = *e;
      return Status::Ok();
    }));
    for (int i = 0; i < n; ++i)
      result.per_image.push_back({entries[b0 + i], errs[i].all, errs[i].near, errs[i].near_pixels, errs[i].scale});
    if (options.progress) options.progress(b0 + n, total);
  }
  std::vector<metrics::DepthErrors> errs, near;
  std::vector<double> scales;
  for (const auto& p : result.per_image) {
    errs.push_back(p.errors);
    if (p.near_pixels > 0) near.push_back(p.near);
    scales.push_back(p.scale);
  }
  ASSIGN_OR_RETURN(result.mean, metrics::MeanErrors(errs));
  result.near_max_depth = options.eigen.near_max_depth;
  result.near_images = static_cast<int>(near.size());
  if (!near.empty()) {
    ASSIGN_OR_RETURN(result.near_mean, metrics::MeanErrors(near));
  }
  result.scale = SummariseScales(scales);
  result.num_images = total;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

StatusOr<EvaluationResult> EvaluateDepth(const DepthEstimator& estimator, const std::string& data_root,
                                         const std::vector<kitti::SplitEntry>& entries,
                                         const EvaluationOptions& options) {
  return EvaluateWith(EstimatorDisparity(estimator), RawImages(data_root), data_root, entries, options);
}

StatusOr<EvaluationResult> EvaluateMedianBaseline(const std::string& data_root,
                                                  const std::vector<kitti::SplitEntry>& entries,
                                                  const EvaluationOptions& options) {
  return EvaluateWith(ConstantDisparity(), RawImages(data_root), data_root, entries, options);
}

}  // namespace scat::eval
