// elastic_transform, pixelate and jpeg_compression (imagecorruptions v1.1.2) and RoboDepth's
// color_quant (PIL ImageOps.posterize).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/corrupt/corruption_impl.h"
#include "core/corrupt/ndimage.h"
#include "core/corrupt/pil_resample.h"

namespace scat::corrupt::internal {

cv::Mat ElasticTransform(const cv::Mat& img, int s, Context& ctx) {
  static const double kAlpha[5] = {250 * 0.05, 250 * 0.065, 250 * 0.085, 250 * 0.1, 250 * 0.12};
  const int H = img.rows, W = img.cols;
  ImageF image(H, W, 3);
  const uint8_t* p = img.ptr<uint8_t>(0);
  for (size_t i = 0; i < image.size(); ++i) image.v[i] = float(p[i]) / 255.f;
  const double sigma_r = H * 0.01, sigma_c = W * 0.01;
  const double max_d = H * 0.005;
  auto field = [&]() {
    ImageD u(H, W, 1);
    for (double& v : u.v) v = ctx.rng.Uniform(-max_d, max_d);
    ImageD g = GaussianFilter(u, sigma_r, sigma_c, BorderMode::kReflect, 3.0);
    std::vector<float> f(g.size());
    for (size_t i = 0; i < g.size(); ++i) f[i] = static_cast<float>(g.v[i] * kAlpha[s]);
    return f;
  };
  const std::vector<float> dx = field();
  const std::vector<float> dy = field();
  std::vector<double> rows(size_t(H) * W), cols(size_t(H) * W);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      rows[i] = double(y) + double(dy[i]);
      cols[i] = double(x) + double(dx[i]);
    }
  const ImageF warped = MapCoordinatesReflect(image, rows, cols);
  return ClipTruncate(warped, 0.f, 1.f, 255.f);
}

cv::Mat ColorQuant(const cv::Mat& img, int s, Context&) {
  static const int kBits[5] = {5, 4, 3, 2, 1};
  const int mask = ~((1 << (8 - kBits[s])) - 1);
  cv::Mat lut(1, 256, CV_8U);
  for (int i = 0; i < 256; ++i) lut.at<uint8_t>(i) = static_cast<uint8_t>(i & mask);
  cv::Mat out;
  cv::LUT(img, lut, out);
  return out;
}

cv::Mat Pixelate(const cv::Mat& img, int s, Context&) {
  static const double kC[5] = {0.6, 0.5, 0.4, 0.3, 0.25};
  const int w = std::max(1, static_cast<int>(img.cols * kC[s]));
  const int h = std::max(1, static_cast<int>(img.rows * kC[s]));
  const cv::Mat small = PilResize(img, w, h, PilFilter::kBox);
  return PilResize(small, img.cols, img.rows, PilFilter::kNearest);
}

StatusOr<cv::Mat> JpegCompression(const cv::Mat& img, int s, Context&) {
  static const int kQuality[5] = {25, 18, 15, 10, 7};
  // Pillow's defaults through OpenCV's libjpeg(-turbo) wrapper: baseline, 4:2:0, no
  // optimised Huffman tables (these do not change pixels), decoded with the default IDCT.
  cv::Mat bgr;
  cv::cvtColor(img, bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> buf;
  // OpenCV 4.6 has no sampling-factor flag; its libjpeg default is 4:2:0, like Pillow's.
  const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY, kQuality[s]};
  if (!cv::imencode(".jpg", bgr, buf, params)) return InternalError("JPEG encoding failed");
  cv::Mat dec = cv::imdecode(buf, cv::IMREAD_COLOR);
  if (dec.empty()) return InternalError("JPEG decoding failed");
  cv::Mat out;
  cv::cvtColor(dec, out, cv::COLOR_BGR2RGB);
  return out;
}

}  // namespace scat::corrupt::internal
