// scat-predict: depth maps for images or a folder of images.
//
//   scat-predict --model M.ckpt --input IMG_OR_DIR --output DIR [--format npy,png16,color]
//
// Writes, per image, <name>.npy (float32 depth), <name>_depth.png (uint16, metres x 256) and
// <name>_color.png (colour-mapped disparity), as chosen. Exit 0 when every image succeeded,
// 1 when any failed (each failure is reported), 2 for bad arguments or an unusable model.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <filesystem>

#include "core/estimator/depth_estimator.h"
#include "core/io/colormap.h"
#include "core/io/depth_png.h"
#include "core/io/file.h"
#include "core/io/image.h"
#include "core/io/npy.h"
#include "core/util/allocator.h"
#include "core/util/threads.h"

namespace fs = std::filesystem;
using namespace scat;

namespace {

Status PredictOne(const DepthEstimator& est, const fs::path& in, const fs::path& out_dir,
                  const std::set<std::string>& formats) {
  ASSIGN_OR_RETURN(cv::Mat img, ReadImage(in.string()));
  ASSIGN_OR_RETURN(DepthResult r, est.Estimate(img, PixelOrder::kBgr));
  const std::string stem = (out_dir / in.stem()).string();
  if (formats.count("npy")) {
    auto t = torch::from_blob(r.depth.data, {r.depth.rows, r.depth.cols}, torch::kFloat32);
    RETURN_IF_ERROR(WriteNpy(stem + ".npy", t));
  }
  if (formats.count("png16")) RETURN_IF_ERROR(WriteDepthPng(stem + "_depth.png", r.depth));
  if (formats.count("color")) {
    ASSIGN_OR_RETURN(cv::Mat color, ColorizeDisparity(r.disparity));
    RETURN_IF_ERROR(WritePng(stem + "_color.png", color));
  }
  return Status::Ok();
}
}  // namespace

int main(int argc, char** argv) {
  scat::ConfigureAllocator();
  CLI::App app{"scat-predict: depth maps from a scatdepth model"};
  std::string model, input, output, device = "cpu", precision = "fp32";
  std::vector<std::string> formats = {"npy", "png16", "color"};
  int threads = 0;
  app.add_option("--model", model, "model checkpoint (.ckpt)")->required();
  app.add_option("--input", input, "an image file or a folder of images")->required();
  app.add_option("--output", output, "output folder (created)")->required();
  app.add_option("--format", formats, "outputs: npy, png16, color (comma-separated)")
      ->delimiter(',')
      ->check(CLI::IsMember({"npy", "png16", "color"}))
      ->capture_default_str();
  app.add_option("--device", device, "cpu, cuda or cuda:N")->capture_default_str();
  app.add_option("--precision", precision, "fp32, bf16 (CPUs with native bfloat16) or auto")->capture_default_str();
  app.add_option("--threads", threads, "intra-op threads (0 = OMP_NUM_THREADS or every core)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  ConfigureTorchThreads(threads);

  std::vector<fs::path> inputs;
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    for (const auto& e : fs::directory_iterator(input, ec))
      if (e.is_regular_file() && HasImageExtension(e.path().string())) inputs.push_back(e.path());
    std::sort(inputs.begin(), inputs.end());
    if (inputs.empty()) {
      spdlog::error("no images (png, jpg, bmp, ppm, tif) in {}", input);
      return 2;
    }
  } else if (fs::exists(input, ec)) {
    inputs.push_back(input);
  } else {
    spdlog::error("input not found: {}", input);
    return 2;
  }

  DepthEstimatorOptions opts;
  opts.device = device;
  opts.precision = precision;
  auto est = DepthEstimator::Create(model, opts);
  if (!est.ok()) {
    spdlog::error("cannot load model: {}", est.status().ToString());
    return 2;
  }
  if (Status s = MakeDirs(output); !s.ok()) {
    spdlog::error("{}", s.ToString());
    return 2;
  }
  std::set<std::string> fset(formats.begin(), formats.end());
  int failed = 0;
  for (const auto& in : inputs) {
    Status s = PredictOne(**est, in, output, fset);
    if (!s.ok()) {
      ++failed;
      spdlog::error("{}: {}", in.string(), s.ToString());
    }
  }
  spdlog::info("{} of {} image(s) written to {}", inputs.size() - failed, inputs.size(), output);
  return failed ? 1 : 0;
}
