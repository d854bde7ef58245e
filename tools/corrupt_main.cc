// scat-corrupt: KITTI-C corruptions of single images or a whole KITTI raw split.
//
//   scat-corrupt --input IMG_OR_DIR --corruption NAME|all --severity 1-5|all --seed 42 --output DIR
//                [--split eigen_test.txt] [--frost-textures DIR] [--size 640x192] [--threads N]
//
// Writes <output>/<corruption>/<severity>/<path relative to the input folder> (as PNG), the
// KITTI-C layout. Frames are first resized to --size with Pillow's Lanczos filter (0x0 keeps
// the size). Resumable: files that already exist are skipped, and every file is written to a
// temporary name and renamed, so an interrupted run never leaves a partial file under a final
// name. Exit 0 when every file was written or skipped, 1 when any failed, 2 for bad arguments.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <opencv2/imgproc.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "core/corrupt/corruption.h"
#include "core/io/file.h"
#include "core/io/image.h"
#include "core/metrics/robustness_sweep.h"
#include "core/util/allocator.h"

namespace fs = std::filesystem;
using namespace scat;

namespace {


struct Input {
  fs::path path;  // to read
  fs::path rel;   // relative output path (extension .png)
};

StatusOr<std::vector<Input>> ListInputs(const std::string& input, const std::string& split) {
  std::vector<Input> out;
  std::error_code ec;
  if (!split.empty()) {
    // Monodepth2 split lines: "<date>/<drive folder> <frame index> <l|r>".
    std::ifstream f(split);
    if (!f) return NotFoundError("split file not found: " + split);
    std::string line;
    while (std::getline(f, line)) {
      std::istringstream ss(line);
      std::string folder, side;
      long frame = -1;
      if (!(ss >> folder >> frame >> side)) continue;
      char name[32];
      std::snprintf(name, sizeof(name), "%010ld.png", frame);
      fs::path rel = fs::path(folder) / (side == "r" ? "image_03" : "image_02") / "data" / name;
      out.push_back({fs::path(input) / rel, rel});
    }
    if (out.empty()) return InvalidArgumentError("no usable lines in split file " + split);
    return out;
  }
  if (fs::is_directory(input, ec)) {
    for (auto it = fs::recursive_directory_iterator(input, ec); it != fs::recursive_directory_iterator(); ++it)
      if (it->is_regular_file() && HasImageExtension(it->path().string())) {
        fs::path rel = fs::relative(it->path(), input);
        out.push_back({it->path(), rel.replace_extension(".png")});
      }
    std::sort(out.begin(), out.end(), [](const Input& a, const Input& b) { return a.rel < b.rel; });
    if (out.empty()) return InvalidArgumentError("no images (png, jpg, bmp, ppm) under " + input);
    return out;
  }
  if (!fs::exists(input, ec)) return NotFoundError("input not found: " + input);
  out.push_back({input, fs::path(input).filename().replace_extension(".png")});
  return out;
}

StatusOr<cv::Mat> LoadFrame(const fs::path& p, int w, int h) {
  ASSIGN_OR_RETURN(cv::Mat bgr, ReadImage(p.string()));
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  if (w > 0 && h > 0 && (rgb.cols != w || rgb.rows != h)) return corrupt::ResizeLanczos(rgb, w, h);
  return rgb;
}

}  // namespace

int main(int argc, char** argv) {
  scat::ConfigureAllocator();
  CLI::App app{"scat-corrupt: KITTI-C (RoboDepth) corruptions"};
  std::string input, output, corruption = "all", severity = "all", split, frost_dir, size = "640x192";
  uint32_t seed = 42;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool list = false;
  app.add_option("--input", input, "an image, or a folder searched recursively (the KITTI raw root with --split)");
  app.add_option("--output", output, "output folder: <corruption>/<severity>/<relative path>");
  app.add_option("--corruption", corruption, "a name, a comma-separated list, or all")->capture_default_str();
  app.add_option("--severity", severity, "a severity 1-5, a list or range (1,3,5 or 1-5), or all")->capture_default_str();
  app.add_option("--seed", seed, "seed of the NumPy-legacy random stream, reset per image and case")
      ->capture_default_str();
  app.add_option("--split", split, "Monodepth2 split file (<date>/<drive> <frame> <l|r>) under --input");
  app.add_option("--frost-textures", frost_dir, "folder with the official frost1.png..frost6.jpg "
                                                "(default: procedural textures)");
  app.add_option("--size", size, "resize frames (Lanczos) to WxH first; 0x0 keeps them")->capture_default_str();
  app.add_option("--threads", threads, "worker threads")->capture_default_str();
  app.add_flag("--list", list, "list the corruptions with their groups and exit");
  CLI11_PARSE(app, argc, argv);

  if (list) {
    for (const auto& c : corrupt::ListCorruptions())
      std::printf("%-18s %-20s %s\n", c.name.c_str(), corrupt::GroupName(c.group),
                  c.deterministic ? "deterministic" : "random");
    return 0;
  }
  if (input.empty() || output.empty()) {
    spdlog::error("--input and --output are required");
    return 2;
  }
  auto names_or = metrics::ParseCorruptionList(corruption);
  auto severities_or = metrics::ParseSeverityList(severity);
  for (const Status& s : {names_or.status(), severities_or.status()}) {
    if (!s.ok()) {
      spdlog::error("{}", s.message());
      return 2;
    }
  }
  const std::vector<std::string> names = std::move(*names_or);
  const std::vector<int> severities = std::move(*severities_or);
  int width = 0, height = 0;
  if (std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2 || width < 0 || height < 0) {
    spdlog::error("--size must be WxH, got '{}'", size);
    return 2;
  }
  corrupt::CorruptOptions options;
  options.seed = seed;
  if (!frost_dir.empty()) {
    auto t = corrupt::FrostTextures::Load(frost_dir);
    if (!t.ok()) {
      spdlog::error("{}", t.status().ToString());
      return 2;
    }
    options.frost_textures = *t;
  }
  auto inputs = ListInputs(input, split);
  if (!inputs.ok()) {
    spdlog::error("{}", inputs.status().ToString());
    return 2;
  }

  // Jobs are (image, case) pairs, image-major, so threads share a frame while it is needed:
  // each frame is decoded once (std::call_once) and freed when its last case is done.
  std::vector<std::pair<std::string, int>> cases;
  for (const auto& n : names)
    for (int s : severities) cases.emplace_back(n, s);
  const size_t n_img = inputs->size(), total = n_img * cases.size();
  std::vector<std::once_flag> loaded(n_img);
  std::vector<std::shared_ptr<StatusOr<cv::Mat>>> frames(n_img);
  std::vector<std::atomic<size_t>> remaining(n_img);
  for (auto& r : remaining) r = cases.size();
  std::atomic<size_t> next{0}, done{0}, skipped{0}, failed{0};
  std::mutex mu;  // guards `frames` slots and the log/progress output
  const bool tty = ::isatty(2);
  auto progress = [&] {
    const size_t d = done.load();
    // On a terminal, a bar redrawn in place; otherwise a line every 10%.
    if (!tty) {
      if (d == total || (total >= 10 && d % (total / 10) == 0))
        spdlog::info("{}/{} done ({} skipped, {} failed)", d, total, skipped.load(), failed.load());
      return;
    }
    const int bar = 40, filled = static_cast<int>(bar * d / std::max<size_t>(total, 1));
    std::fprintf(stderr, "\r[%s%s] %zu/%zu (%zu skipped, %zu failed)", std::string(filled, '=').c_str(),
                 std::string(bar - filled, ' ').c_str(), d, total, skipped.load(), failed.load());
  };
  auto worker = [&] {
    for (size_t k; (k = next++) < total;) {
      const size_t i = k / cases.size();
      const auto& [n, s] = cases[k % cases.size()];
      const fs::path dst = fs::path(output) / n / std::to_string(s) / (*inputs)[i].rel;
      Status st;
      if (fs::exists(dst)) {
        ++skipped;
      } else {
        std::call_once(loaded[i], [&] {
          auto f = std::make_shared<StatusOr<cv::Mat>>(LoadFrame((*inputs)[i].path, width, height));
          std::lock_guard<std::mutex> l(mu);
          frames[i] = f;
        });
        std::shared_ptr<StatusOr<cv::Mat>> frame;
        {
          std::lock_guard<std::mutex> l(mu);
          frame = frames[i];
        }
        st = frame ? frame->status() : InternalError("frame already released");
        if (st.ok()) {
          auto out = corrupt::Corrupt(**frame, n, s, options);
          st = out.status();
          if (st.ok()) {
            cv::Mat bgr;
            cv::cvtColor(*out, bgr, cv::COLOR_RGB2BGR);
            st = WritePng(dst.string(), bgr);  // temp file + rename
          }
        }
      }
      std::lock_guard<std::mutex> l(mu);
      if (!st.ok()) {
        ++failed;
        spdlog::error("{} {}/{}: {}", (*inputs)[i].path.string(), n, s, st.ToString());
      }
      if (--remaining[i] == 0) frames[i].reset();
      ++done;
      progress();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  if (tty) std::fprintf(stderr, "\n");
  spdlog::info("{} written, {} skipped (already there), {} failed, under {}", total - skipped - failed,
               skipped.load(), failed.load(), output);
  return failed ? 1 : 0;
}
