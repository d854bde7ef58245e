// scat-eval: Eigen-protocol depth evaluation of a model (or of the median baseline) on a
// Monodepth2 split, optionally with the KITTI-C robustness metrics.
//
//   scat-eval (--model M.ckpt | --baseline median) --data DIR --split FILE --gt velodyne|annotated
//             [--report FILE.md] [--json FILE.json] [--store] [--no-median-scaling]
//             [--device cpu] [--precision fp32|bf16|auto] [--batch N]
//             [--max-images N] [--corruptions all|LIST [--severities LIST] [--kittic DIR]
//              [--ce-reference REPORT.json] [--chart FILE.png]]
//
// Prints the Markdown report to stdout (logs go to stderr). --store records the results in
// the checkpoint's metadata under evaluation["<split stem>_<gt>"] (+ "_metric" with
// --no-median-scaling) and rewrites it atomically.
// Exit 0 on success, 1 when the evaluation fails (a missing image or ground-truth file, ...),
// 2 for bad arguments or an unusable model. See docs/evaluation.md.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "core/checkpoint/metadata.h"
#include "core/corrupt/frost_textures.h"
#include "core/estimator/depth_estimator.h"
#include "core/io/file.h"
#include "core/kitti/split.h"
#include "core/metrics/robustness_sweep.h"
#include "core/util/allocator.h"
#include "core/util/threads.h"
#include "trainer/eval/evaluation_store.h"
#include "trainer/eval/evaluator.h"
#include "trainer/eval/ground_truth.h"
#include "trainer/eval/robustness_eval.h"
#include "trainer/eval/rr_chart.h"

using namespace scat;

namespace {

constexpr int kEvalFailed = 1;
constexpr int kBadArguments = 2;

int Fail(int code, const Status& s) {
  spdlog::error("{}", s.ToString());
  return code;
}

nlohmann::json PerImageJson(const eval::EvaluationResult& r) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : r.per_image) {
    nlohmann::json e = eval::ErrorsToJson(p.errors);
    e["folder"] = p.entry.folder;
    e["frame"] = p.entry.frame;
    e["side"] = std::string(1, p.entry.side);
    e["scale"] = p.scale;
    e["near_pixels"] = p.near_pixels;
    if (p.near_pixels > 0) e["near"] = eval::ErrorsToJson(p.near);
    a.push_back(e);
  }
  return a;
}

std::string Fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  scat::ConfigureAllocator();
  spdlog::set_default_logger(spdlog::stderr_color_mt("scat-eval"));
  CLI::App app{"scat-eval: Eigen-protocol depth evaluation and KITTI-C robustness metrics"};
  std::string model, baseline, data, split, gt_name, report, json_path, device = "cpu", precision = "fp32";
  bool flip_average = false;
  std::string corruptions, severities = "1-5", kittic, ce_reference, chart, frost_dir;
  int batch = 8, max_images = 0, threads = 0;
  uint32_t seed = 42;
  bool store = false, no_median_scaling = false;
  auto* model_opt = app.add_option("--model", model, "model checkpoint (.ckpt)");
  auto* baseline_opt = app.add_option("--baseline", baseline, "evaluate a baseline instead of a model: median")
                           ->check(CLI::IsMember({"median"}));
  model_opt->excludes(baseline_opt);
  app.add_option("--data", data, "dataset root in the KITTI raw layout")->required();
  app.add_option("--split", split, "Monodepth2 split file: <date>/<drive> <frame> <l|r> per line")->required();
  app.add_option("--gt", gt_name, "ground truth: velodyne (projected LiDAR) or annotated (uint16 PNG)")
      ->required()
      ->check(CLI::IsMember({"velodyne", "annotated"}));
  app.add_option("--report", report, "write the Markdown report here as well");
  app.add_option("--json", json_path, "write the JSON report here");
  app.add_flag("--store", store, "record the results in the checkpoint's metadata (rewritten atomically)")
      ->needs(model_opt);
  app.add_option("--device", device, "cpu, cuda or cuda:N")->capture_default_str();
  app.add_option("--precision", precision, "fp32, bf16 (CPUs with native bfloat16) or auto")->capture_default_str();
  app.add_flag("--flip-average", flip_average,
               "average each image's disparity with its mirror image's (Monodepth2's post-processing; twice the work)");
  app.add_option("--batch", batch, "images per forward")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--max-images", max_images, "evaluate at most N entries, evenly spaced (0 = all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads, "threads loading images and ground truth (0 = all cores)")
      ->capture_default_str();
  auto* corr_opt = app.add_option("--corruptions", corruptions,
                                  "KITTI-C robustness: all, or a comma-separated list of corruptions");
  app.add_option("--severities", severities, "severities to average: e.g. 1-5 or 1,3,5")
      ->capture_default_str()
      ->needs(corr_opt);
  app.add_option("--kittic", kittic, "read corrupted images from <DIR>/<corruption>/<severity>/<image path> "
                                     "instead of corrupting on the fly")
      ->needs(corr_opt);
  app.add_option("--ce-reference", ce_reference,
                 "normalise CE by this report's DEE table (a scat-eval --json file) instead of "
                 "RoboDepth's MonoDepth2")
      ->needs(corr_opt);
  app.add_option("--chart", chart, "write a PNG bar chart of the per-corruption RR")->needs(corr_opt);
  app.add_option("--seed", seed, "on-the-fly corruption seed")->capture_default_str()->needs(corr_opt);
  app.add_option("--frost-textures", frost_dir, "official frost texture files for on-the-fly frost")
      ->needs(corr_opt);
  auto* metric_opt =
      app.add_flag("--no-median-scaling", no_median_scaling,
                   "compare the model's depth in metres (its depth_scale, e.g. stereo-trained) with the ground "
                   "truth as it is, instead of scaling each prediction to the ground truth's median")
          ->needs(model_opt);
  // KITTI-C's CE references are median-scaled errors.
  metric_opt->excludes(corr_opt);
  double near_max_depth = 15;
  app.add_option("--near-max-depth", near_max_depth,
                 "also report the errors over ground truth below this depth, metres (the near range where "
                 "obstacles are; 0 = off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 80.0));
  CLI11_PARSE(app, argc, argv);
  ConfigureTorchThreads();
  if (model.empty() && baseline.empty()) {
    spdlog::error("give --model M.ckpt or --baseline median");
    return kBadArguments;
  }

  auto gt = eval::ParseGtSource(gt_name);
  if (!gt.ok()) return Fail(kBadArguments, gt.status());
  auto entries = kitti::ReadSplitFile(split);
  if (!entries.ok()) return Fail(kBadArguments, entries.status().WithContext("split file"));

  // Robustness options are checked before the (possibly long) clean evaluation.
  std::optional<eval::RobustnessOptions> robust;
  if (!corruptions.empty()) {
    eval::RobustnessOptions r;
    auto names = metrics::ParseCorruptionList(corruptions);
    if (!names.ok()) return Fail(kBadArguments, names.status());
    r.corruptions = *names;
    auto sevs = metrics::ParseSeverityList(severities);
    if (!sevs.ok()) return Fail(kBadArguments, sevs.status());
    r.severities = *sevs;
    r.kittic_dir = kittic;
    r.seed = seed;
    if (!kittic.empty() && !std::filesystem::is_directory(kittic))
      return Fail(kBadArguments, NotFoundError("KITTI-C folder not found: " + kittic));
    if (!frost_dir.empty()) {
      auto tex = corrupt::FrostTextures::Load(frost_dir);
      if (!tex.ok()) return Fail(kBadArguments, tex.status());
      r.frost_textures = *tex;
    }
    if (!ce_reference.empty()) {
      auto text = ReadFile(ce_reference);
      if (!text.ok()) return Fail(kBadArguments, text.status().WithContext("CE reference"));
      nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
      if (j.is_discarded())
        return Fail(kBadArguments, InvalidArgumentError("CE reference " + ce_reference + " is not JSON"));
      auto table = eval::ReferenceFromReport(j);
      if (!table.ok()) return Fail(kBadArguments, table.status().WithContext(ce_reference));
      r.reference = *table;
    }
    r.on_case = [](const std::string& name, int sev) { spdlog::info("robustness: {} severity {}", name, sev); };
    robust = r;
  }

  if (store && flip_average) {
    return Fail(kBadArguments, InvalidArgumentError("--store records the model's own numbers; drop --flip-average"));
  }
  if (store && precision != "fp32") {
    return Fail(kBadArguments, InvalidArgumentError("--store records the model's fp32 numbers; drop --precision " + precision));
  }
  std::unique_ptr<DepthEstimator> estimator;
  if (!model.empty()) {
    DepthEstimatorOptions eo;
    eo.device = device;
    eo.precision = precision;
    eo.flip_average = flip_average;
    eo.max_batch = batch;
    auto est = DepthEstimator::Create(model, eo);
    if (!est.ok()) return Fail(kBadArguments, est.status().WithContext("cannot load model"));
    estimator = std::move(*est);
  }
  const eval::DisparityFn predict =
      estimator ? eval::EstimatorDisparity(*estimator) : eval::ConstantDisparity();
  const std::string name = estimator ? std::filesystem::path(model).stem().string() : "median baseline";

  eval::EvaluationOptions opts;
  opts.gt = *gt;
  opts.eigen.median_scaling = !no_median_scaling;
  opts.eigen.near_max_depth = near_max_depth;
  opts.batch_size = batch;
  opts.max_images = max_images;
  opts.threads = threads;
  int last_logged = -1;
  opts.progress = [&last_logged](int done, int total) {
    const int decile = 10 * done / total;
    if (decile != last_logged) spdlog::info("{}/{} images", done, total);
    last_logged = decile;
  };
  auto result = eval::EvaluateWith(predict, eval::RawImages(data), data, *entries, opts);
  if (!result.ok()) return Fail(kEvalFailed, result.status());
  spdlog::info("{} images in {:.2f} s", result->num_images, result->seconds);

  std::optional<eval::RobustnessResult> rob;
  if (robust) {
    opts.progress = nullptr;
    auto r = eval::EvaluateRobustness(predict, data, *entries, opts, *robust, &*result);
    if (!r.ok()) return Fail(kEvalFailed, r.status());
    rob = std::move(*r);
  }

  std::string md = "# Depth evaluation: " + name + "\n\n";
  md += "- data: `" + data + "`, split: `" + split + "` (" + std::to_string(result->num_images) + " images)\n";
  md += "- ground truth: " + std::string(eval::GtSourceName(*gt)) +
        ", Eigen crop, depth range 1e-3..80 m, " +
        (no_median_scaling ? "no median scaling (depth_scale " + Fixed(estimator->metadata().depth_scale, 3) + " m per unit)"
                           : std::string("per-image median scaling")) +
        "\n";
  if (estimator) {
    md += "- model: `" + model + "` (" + estimator->metadata().training_mode + ", " +
          std::to_string(estimator->input_width()) + "x" + std::to_string(estimator->input_height()) + ")\n";
  }
  md += "- time: " + Fixed(result->seconds, 2) + " s\n\n";
  md += result->ToMarkdown(name);
  md += "\nScale (median gt / median prediction, per image): mean " + Fixed(result->scale.mean, 3) + ", std " +
        Fixed(result->scale.stddev, 3) + " (cv " + Fixed(result->scale.cv, 3) + "), range " + Fixed(result->scale.min, 3) +
        "-" + Fixed(result->scale.max, 3) + ".\n";
  if (rob) {
    md += "\n## Robustness (KITTI-C" + std::string(kittic.empty() ? ", corrupted on the fly" : ": " + kittic) +
          ")\n\nCE relative to " + (ce_reference.empty() ? "RoboDepth's MonoDepth2 R18" : "`" + ce_reference + "`") +
          ".\n\n" + rob->ToMarkdown(name);
  }
  std::cout << md << std::flush;

  nlohmann::json j = result->ToJson();
  j["num_images"] = result->num_images;
  j["gt"] = eval::GtSourceName(*gt);
  j["median_scaling"] = !no_median_scaling;
  j["split"] = split;
  j["data"] = data;
  j[estimator ? "model" : "baseline"] = estimator ? model : baseline;
  j["seconds"] = result->seconds;
  j.update(result->RangesToJson());
  if (rob) j["robustness"] = rob->ToJson();

  Status s;
  if (!report.empty() && !(s = WriteFileAtomic(report, md)).ok()) return Fail(kEvalFailed, s);
  if (!json_path.empty()) {
    nlohmann::json full = j;
    full["per_image"] = PerImageJson(*result);
    if (!(s = WriteFileAtomic(json_path, full.dump(2) + "\n")).ok()) return Fail(kEvalFailed, s);
  }
  if (!chart.empty() && rob) {
    eval::RrChartOptions co;
    co.title = "Resilience rate per corruption: " + name;
    if (!(s = eval::WriteRrChart(chart, rob->summary, co)).ok()) return Fail(kEvalFailed, s);
  }
  if (store) {
    nlohmann::json stored = j;
    stored.erase("model");
    stored["evaluated_at"] = UtcTimestamp();
    if (stored.contains("robustness")) stored["robustness"].erase("cases");
    const std::string key = eval::EvaluationKey(split, *gt) + (no_median_scaling ? "_metric" : "");
    if (!(s = eval::StoreEvaluation(model, key, stored)).ok()) return Fail(kEvalFailed, s);
    spdlog::info("stored as evaluation[\"{}\"] in {}", key, model);
  }
  return 0;
}
