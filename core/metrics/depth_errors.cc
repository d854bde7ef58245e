// Eigen depth errors; see depth_errors.h.
#include "core/metrics/depth_errors.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace scat::metrics {
namespace {
double Median(std::vector<double> v) {
  const size_t n = v.size();
  std::nth_element(v.begin(), v.begin() + n / 2, v.end());
  const double hi = v[n / 2];
  if (n % 2) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + n / 2));  // np.median's mean of the middle two
}
}  // namespace

StatusOr<DepthErrors> ComputeDepthErrors(const std::vector<double>& gt, const std::vector<double>& pred) {
  if (gt.empty() || gt.size() != pred.size())
    return InvalidArgumentError("depth errors need equally many (>0) ground-truth and predicted values");
  DepthErrors e;
  double log_sq = 0, sq = 0;
  for (size_t i = 0; i < gt.size(); ++i) {
    const double g = gt[i], p = pred[i];
    const double thresh = std::max(g / p, p / g);
    e.a1 += thresh < 1.25;
    e.a2 += thresh < 1.25 * 1.25;
    e.a3 += thresh < 1.25 * 1.25 * 1.25;
    sq += (g - p) * (g - p);
    const double l = std::log(g) - std::log(p);
    log_sq += l * l;
    e.abs_rel += std::fabs(g - p) / g;
    e.sq_rel += (g - p) * (g - p) / g;
  }
  const double n = double(gt.size());
  e.a1 /= n; e.a2 /= n; e.a3 /= n;
  e.abs_rel /= n; e.sq_rel /= n;
  e.rmse = std::sqrt(sq / n);
  e.rmse_log = std::sqrt(log_sq / n);
  return e;
}

StatusOr<DepthErrors> EvaluateDisparity(const cv::Mat& gt, const cv::Mat& disparity,
                                        const EigenEvalOptions& o) {
  ASSIGN_OR_RETURN(ImageDepthErrors e, EvaluateDisparityRanges(gt, disparity, o));
  return e.all;
}

StatusOr<ImageDepthErrors> EvaluateDisparityRanges(const cv::Mat& gt, const cv::Mat& disparity,
                                                   const EigenEvalOptions& o) {
  if (gt.empty() || disparity.empty()) return InvalidArgumentError("empty ground truth or disparity");
  if (gt.type() != CV_32F || disparity.type() != CV_32F)
    return InvalidArgumentError("ground truth and disparity must be CV_32F single-channel");
  cv::Mat disp;
  cv::resize(disparity, disp, gt.size(), 0, 0, cv::INTER_LINEAR);
  const int h = gt.rows, w = gt.cols;
  int r0 = 0, r1 = h, c0 = 0, c1 = w;
  if (o.eigen_crop) {
    r0 = int(0.40810811 * h); r1 = int(0.99189189 * h);
    c0 = int(0.03594771 * w); c1 = int(0.96405229 * w);
  }
  std::vector<double> g, p;
  for (int y = r0; y < r1; ++y)
    for (int x = c0; x < c1; ++x) {
      const double d = gt.at<float>(y, x);
      if (d > o.min_depth && d < o.max_depth) {
        g.push_back(d);
        p.push_back(1.0 / disp.at<float>(y, x));
      }
    }
  if (g.empty()) return InvalidArgumentError("no valid ground-truth depth inside the evaluation mask");
  ImageDepthErrors out;
  out.scale = Median(g) / Median(p);
  if (o.median_scaling)
    for (double& v : p) v *= out.scale;
  for (double& v : p) v = std::min(std::max(v, o.min_depth), o.max_depth);
  ASSIGN_OR_RETURN(out.all, ComputeDepthErrors(g, p));
  if (o.near_max_depth > 0) {
    std::vector<double> gn, pn;
    for (size_t i = 0; i < g.size(); ++i)
      if (g[i] < o.near_max_depth) gn.push_back(g[i]), pn.push_back(p[i]);
    out.near_pixels = static_cast<int>(gn.size());
    if (!gn.empty()) {
      ASSIGN_OR_RETURN(out.near, ComputeDepthErrors(gn, pn));
    }
  }
  return out;
}

StatusOr<DepthErrors> MeanErrors(const std::vector<DepthErrors>& v) {
  if (v.empty()) return InvalidArgumentError("no per-image errors to average");
  DepthErrors m;
  for (const auto& e : v) {
    m.abs_rel += e.abs_rel; m.sq_rel += e.sq_rel; m.rmse += e.rmse; m.rmse_log += e.rmse_log;
    m.a1 += e.a1; m.a2 += e.a2; m.a3 += e.a3;
  }
  const double n = double(v.size());
  m.abs_rel /= n; m.sq_rel /= n; m.rmse /= n; m.rmse_log /= n; m.a1 /= n; m.a2 /= n; m.a3 /= n;
  return m;
}

}  // namespace scat::metrics
