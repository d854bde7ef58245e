// frost of imagecorruptions v1.1.2: a randomly chosen, rescaled and cropped texture blended in.
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "core/corrupt/corruption_impl.h"

namespace scat::corrupt::internal {

StatusOr<cv::Mat> Frost(const cv::Mat& img, int s, Context& ctx) {
  static const double kC[5][2] = {{1, 0.4}, {0.8, 0.6}, {0.7, 0.7}, {0.65, 0.7}, {0.6, 0.75}};
  const auto& draws = ctx.options.draws;
  auto textures = ctx.options.frost_textures ? ctx.options.frost_textures : FrostTextures::Procedural();
  int idx = static_cast<int>(ctx.rng.RandInt(0, 5));
  if (draws.frost_texture) idx = *draws.frost_texture;
  if (idx < 0 || idx >= textures->count())
    return InvalidArgumentError("frost texture index " + std::to_string(idx) + " out of range");
  const cv::Mat& frost = textures->texture(idx);
  const int fh = frost.rows, fw = frost.cols, xh = img.rows, xw = img.cols;
  double scale = 1;
  if (fh >= xh && fw >= xw) {
    scale = 1;
  } else if (fh < xh && fw >= xw) {
    scale = double(xh) / fh;
  } else if (fh >= xh && fw < xw) {
    scale = double(xw) / fw;
  } else {
    scale = std::max(double(xh) / fh, double(xw) / fw);
  }
  scale *= 1.1;
  const cv::Size new_size(static_cast<int>(std::ceil(fw * scale)), static_cast<int>(std::ceil(fh * scale)));
  cv::Mat rescaled;
  cv::resize(frost, rescaled, new_size, 0, 0, cv::INTER_CUBIC);
  int row = 0, col = 0;
  // np.random.randint(0, n) with n == 0 raises in NumPy; a texture exactly fitting the image
  // has only one crop.
  if (rescaled.rows - xh > 0) row = static_cast<int>(ctx.rng.RandInt(0, rescaled.rows - xh));
  if (rescaled.cols - xw > 0) col = static_cast<int>(ctx.rng.RandInt(0, rescaled.cols - xw));
  if (draws.frost_crop_row) row = *draws.frost_crop_row;
  if (draws.frost_crop_col) col = *draws.frost_crop_col;
  if (row < 0 || col < 0 || row + xh > rescaled.rows || col + xw > rescaled.cols)
    return InvalidArgumentError("frost crop outside the rescaled texture");
  const double c0 = kC[s][0], c1 = kC[s][1];
  cv::Mat out(xh, xw, CV_8UC3);
  for (int y = 0; y < xh; ++y) {
    const uint8_t* p = img.ptr<uint8_t>(y);
    const uint8_t* f = rescaled.ptr<uint8_t>(y + row) + size_t(col) * 3;
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < xw; ++x)
      for (int ch = 0; ch < 3; ++ch) {
        const double v = c0 * double(p[3 * x + ch]) + c1 * double(f[3 * x + (2 - ch)]);
        o[3 * x + ch] = static_cast<uint8_t>(std::min(std::max(v, 0.), 255.));
      }
  }
  return out;
}

}  // namespace scat::corrupt::internal
