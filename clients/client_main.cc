// scat-client: command-line client of scat-serve (docs/server.md).
//
//   scat-client health   --server HOST:PORT              exit 0 only when ready
//   scat-client info     --server HOST:PORT              model metadata
//   scat-client estimate --server HOST:PORT --input IMG_OR_DIR --output DIR [--format png16,npy,color]
//   scat-client stress   --server HOST:PORT --input IMG [--ground-truth GT.png] [--corruptions a,b|all]
//                        [--severities 1,3,5]            prints the robustness table
//   scat-client bench    --server HOST:PORT (--input IMG | --synthetic 640x192) --concurrency N
//                        (--seconds T | --requests K)    throughput and p50/p90/p99 latency
//   scat-client stream   --server HOST:PORT --input DIR [--output DIR] [--repeat N]
//                        a folder of frames as one stream: fps and latency
//   scat-client reload   --server HOST:PORT [--checkpoint NAME]
//   scat-client probe    --server HOST:PORT              the latest live robustness probe
//   (--token-file FILE sends the server's bearer token; --tls-ca CA.pem [--tls-cert C.pem
//    --tls-key K.pem] speak TLS / mutual TLS, --tls with the system's roots)
//
// Errors print the gRPC status name and message and exit 1 (2 for bad arguments).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "clients/cpp/depth_client.h"

using namespace scat::client;
namespace fs = std::filesystem;
using Health = grpc::health::v1::HealthCheckResponse;

namespace {

int Fail(const std::string& what, const grpc::Status& s) {
  std::fprintf(stderr, "scat-client: %s failed: %s\n", what.c_str(), Describe(s).c_str());
  return 1;
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else if (c != ' ') {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

bool IsImage(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".ppm";
}

int HealthCmd(const DepthClient& c) {
  Health::ServingStatus live, ready;
  grpc::Status s = c.HealthCheck("", &live);
  if (!s.ok()) return Fail("health check", s);
  s = c.HealthCheck("scatdepth.v1.DepthService", &ready);
  if (!s.ok()) return Fail("health check", s);
  std::printf("live: %s\nready: %s\n", Health::ServingStatus_Name(live).c_str(),
              Health::ServingStatus_Name(ready).c_str());
  return ready == Health::SERVING ? 0 : 1;
}

int Info(const DepthClient& c) {
  pb::GetModelMetadataResponse m;
  grpc::Status s = c.GetModelMetadata(&m);
  if (!s.ok()) return Fail("GetModelMetadata", s);
  std::printf("model: %s\nversion: %s\ntraining_mode: %s\ncheckpoint: %s\n", m.model().model_id().c_str(),
              m.model().version().c_str(), m.model().training_mode().c_str(), m.checkpoint_path().c_str());
  std::printf("architecture: ResNet-%u, kappa %g (%s), input %ux%u, depth %g-%g m, depth_scale %g\n",
              m.num_layers(), m.kappa(), m.kappa_form().c_str(), m.input_width(), m.input_height(), m.min_depth(),
              m.max_depth(), m.depth_scale());
  std::printf("precision: %s\n", m.precision().c_str());
  std::printf("created_at: %s\nproject_version: %s\nload_seconds: %.3f\nmetadata: %s\n", m.created_at().c_str(),
              m.project_version().c_str(), m.load_seconds(), m.metadata_json().c_str());
  return 0;
}

// The images of a folder (sorted by name), or the one file given.
std::vector<fs::path> ListImages(const std::string& input) {
  std::vector<fs::path> files;
  if (fs::is_directory(input)) {
    for (const auto& e : fs::directory_iterator(input))
      if (e.is_regular_file() && IsImage(e.path())) files.push_back(e.path());
    std::sort(files.begin(), files.end());
  } else {
    files.push_back(input);
  }
  return files;
}

int Estimate(const DepthClient& c, const std::string& input, const std::string& output, const std::string& formats,
             float scale) {
  const std::vector<fs::path> files = ListImages(input);
  if (files.empty()) {
    std::fprintf(stderr, "scat-client: no images in %s\n", input.c_str());
    return 2;
  }
  std::error_code ec;
  fs::create_directories(output, ec);
  struct Format {
    pb::OutputFormat proto;
    std::string suffix;
  };
  std::vector<Format> wanted;
  for (const auto& f : Split(formats)) {
    if (f == "png16") wanted.push_back({pb::OUTPUT_FORMAT_PNG16, "_depth.png"});
    else if (f == "npy") wanted.push_back({pb::OUTPUT_FORMAT_FLOAT32, ".npy"});
    else if (f == "color") wanted.push_back({pb::OUTPUT_FORMAT_COLOR_PNG, "_color.png"});
    else {
      std::fprintf(stderr, "scat-client: unknown format '%s' (png16, npy, color)\n", f.c_str());
      return 2;
    }
  }
  int failed = 0;
  for (const auto& file : files) {
    pb::EstimateRequest req;
    if (!ReadFileBytes(file.string(), req.mutable_image()->mutable_encoded())) {
      std::fprintf(stderr, "scat-client: cannot read %s\n", file.c_str());
      ++failed;
      continue;
    }
    req.mutable_options()->set_scale(scale);
    req.mutable_options()->set_request_id(file.filename().string());
    for (const auto& f : wanted) {
      req.mutable_options()->set_output_format(f.proto);
      pb::EstimateResponse resp;
      grpc::Status s = c.Estimate(req, &resp);
      if (!s.ok()) {
        Fail("Estimate " + file.string(), s);
        ++failed;
        break;
      }
      const std::string out = (fs::path(output) / (file.stem().string() + f.suffix)).string();
      const std::string bytes = f.proto == pb::OUTPUT_FORMAT_FLOAT32
                                    ? EncodeNpyFloat32(resp.depth(), resp.height(), resp.width())
                                    : resp.depth();
      if (!WriteFileAtomic(out, bytes)) {
        std::fprintf(stderr, "scat-client: cannot write %s\n", out.c_str());
        ++failed;
        continue;
      }
      std::printf("%s -> %s (%ux%u, median %.3f, server %.1f ms: queue %.1f, inference %.1f, batch %u)\n",
                  file.c_str(), out.c_str(), resp.width(), resp.height(), resp.stats().median(),
                  1000 * resp.timings().total_seconds(), 1000 * resp.timings().queue_seconds(),
                  1000 * resp.timings().inference_seconds(), resp.timings().batch_size());
    }
  }
  return failed == 0 ? 0 : 1;
}

void PrintReport(const pb::StressReport& r);

int Stress(const DepthClient& c, const std::string& input, const std::string& gt, const std::string& corruptions,
           const std::string& severities, uint32_t seed) {
  pb::StressTestRequest req;
  if (!ReadFileBytes(input, req.mutable_image()->mutable_encoded())) {
    std::fprintf(stderr, "scat-client: cannot read %s\n", input.c_str());
    return 2;
  }
  if (!gt.empty() && !ReadFileBytes(gt, req.mutable_ground_truth_png16())) {
    std::fprintf(stderr, "scat-client: cannot read %s\n", gt.c_str());
    return 2;
  }
  for (const auto& name : Split(corruptions)) req.add_corruptions(name);
  for (const auto& s : Split(severities)) {
    try {
      req.add_severities(std::stoi(s));
    } catch (const std::exception&) {
      std::fprintf(stderr, "scat-client: bad severity '%s'\n", s.c_str());
      return 2;
    }
  }
  req.set_seed(seed);
  pb::StressReport r;
  grpc::Status s = c.StressTest(
      req,
      [](const pb::StressProgress& p) {
        std::fprintf(stderr, "\r[%u/%u] %s %d", p.done(), p.total(), p.last_case().corruption().c_str(),
                     p.last_case().severity());
      },
      &r);
  std::fprintf(stderr, "\n");
  if (!s.ok()) return Fail("StressTest", s);
  PrintReport(r);
  return 0;
}

void PrintReport(const pb::StressReport& r) {
  std::printf("model %s (%s), %d cases in %.2f s, scored against the %s\n", r.model().model_id().c_str(),
              r.model().version().c_str(), r.cases_size(), r.total_seconds(),
              r.reference() == "ground_truth" ? "ground truth" : "clean prediction");
  std::printf("%-18s %8s %8s %8s %8s %8s\n", "corruption", "abs_rel", "a1", "DEE", "CE", "RR");
  for (const auto& k : r.corruptions())
    std::printf("%-18s %8.3f %8.3f %8.3f %8.1f %8.1f\n", k.corruption().c_str(), k.abs_rel(), k.a1(), k.dee(),
                100 * k.ce(), 100 * k.rr());
  std::printf("DEE clean %.3f   mCE %.2f   mRR %.2f\n", r.dee_clean(), r.mce(), r.mrr());
}

int Bench(const DepthClient& c, const std::string& input, const std::string& synthetic, int concurrency,
          double seconds, int64_t requests) {
  pb::EstimateRequest req;
  if (!synthetic.empty()) {
    unsigned w = 0, h = 0;
    if (std::sscanf(synthetic.c_str(), "%ux%u", &w, &h) != 2 || w == 0 || h == 0) {
      std::fprintf(stderr, "scat-client: --synthetic wants WxH, e.g. 640x192\n");
      return 2;
    }
    auto* raw = req.mutable_image()->mutable_raw();
    raw->set_width(w);
    raw->set_height(h);
    raw->set_format(pb::PIXEL_FORMAT_BGR8);
    std::string data(static_cast<size_t>(w) * h * 3, '\0');
    std::mt19937 rng(1);
    for (auto& b : data) b = static_cast<char>(rng() & 0xff);
    raw->set_data(data);
  } else if (!ReadFileBytes(input, req.mutable_image()->mutable_encoded())) {
    std::fprintf(stderr, "scat-client: cannot read %s (or give --synthetic WxH)\n", input.c_str());
    return 2;
  }
  req.mutable_options()->set_output_format(pb::OUTPUT_FORMAT_FLOAT32);
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto stop_at = start + std::chrono::milliseconds(static_cast<int64_t>(1000 * seconds));
  std::atomic<int64_t> issued{0};
  std::mutex mu;
  std::vector<double> latencies;
  std::map<std::string, int64_t> errors;
  double server_total = 0, inference_total = 0;
  std::vector<std::thread> threads;
  for (int t = 0; t < concurrency; ++t) {
    threads.emplace_back([&] {
      while (Clock::now() < stop_at && (requests <= 0 || issued.fetch_add(1) < requests)) {
        pb::EstimateResponse resp;
        const auto t0 = Clock::now();
        grpc::Status s = c.Estimate(req, &resp);
        const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
        std::lock_guard<std::mutex> lock(mu);
        if (s.ok()) {
          latencies.push_back(dt);
          server_total += resp.timings().total_seconds();
          inference_total += resp.timings().inference_seconds();
        } else {
          ++errors[StatusCodeName(s.error_code())];
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  std::sort(latencies.begin(), latencies.end());
  auto pct = [&](double p) {
    if (latencies.empty()) return 0.0;
    size_t i = static_cast<size_t>(p * (latencies.size() - 1) + 0.5);
    return 1000 * latencies[std::min(i, latencies.size() - 1)];
  };
  const size_t n = latencies.size();
  std::printf("concurrency %d, %.2f s: %zu ok, %.2f frames/s\n", concurrency, elapsed, n, n / elapsed);
  std::printf("latency ms: p50 %.2f  p90 %.2f  p99 %.2f  (server total mean %.2f, inference mean %.2f)\n",
              pct(0.5), pct(0.9), pct(0.99), n ? 1000 * server_total / n : 0.0, n ? 1000 * inference_total / n : 0.0);
  for (const auto& [code, count] : errors) std::printf("errors %s: %ld\n", code.c_str(), static_cast<long>(count));
  return n > 0 ? 0 : 1;
}


int Stream(const DepthClient& c, const std::string& input, const std::string& output, int repeat) {
  const std::vector<fs::path> files = ListImages(input);
  std::vector<std::string> frames(files.size());
  for (size_t i = 0; i < files.size(); ++i)
    if (!ReadFileBytes(files[i].string(), &frames[i])) {
      std::fprintf(stderr, "scat-client: cannot read %s\n", files[i].c_str());
      return 2;
    }
  if (frames.empty()) {
    std::fprintf(stderr, "scat-client: no images in %s\n", input.c_str());
    return 2;
  }
  if (!output.empty()) {
    std::error_code ec;
    fs::create_directories(output, ec);
  }
  using Clock = std::chrono::steady_clock;
  const size_t total = frames.size() * static_cast<size_t>(std::max(1, repeat));
  std::vector<Clock::time_point> sent(total);
  std::mutex mu;
  grpc::ClientContext ctx;  // no deadline: a stream lasts as long as the feed
  if (!c.options().bearer_token.empty()) ctx.AddMetadata("authorization", "Bearer " + c.options().bearer_token);
  auto stream = c.stub().EstimateStream(&ctx);
  const auto start = Clock::now();
  std::thread writer([&] {
    for (size_t i = 0; i < total; ++i) {
      pb::EstimateRequest req;
      req.mutable_image()->set_encoded(frames[i % frames.size()]);
      req.mutable_options()->set_output_format(pb::OUTPUT_FORMAT_PNG16);
      {
        std::lock_guard<std::mutex> lock(mu);
        sent[i] = Clock::now();
      }
      if (!stream->Write(req)) break;
    }
    stream->WritesDone();
  });
  std::vector<double> latencies;
  int errors = 0;
  pb::StreamResponse r;
  while (stream->Read(&r)) {
    const auto now = Clock::now();
    const size_t i = r.sequence();
    if (i < total) {
      std::lock_guard<std::mutex> lock(mu);
      latencies.push_back(std::chrono::duration<double>(now - sent[i]).count());
    }
    if (r.error_code() != 0) {
      ++errors;
      std::fprintf(stderr, "frame %zu: %s: %s\n", i, StatusCodeName(static_cast<grpc::StatusCode>(r.error_code())),
                   r.error_message().c_str());
      continue;
    }
    if (!output.empty() && i < frames.size()) {
      const std::string out = (fs::path(output) / (files[i].stem().string() + "_depth.png")).string();
      if (!WriteFileAtomic(out, r.response().depth())) ++errors;
    }
  }
  writer.join();
  grpc::Status s = stream->Finish();
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  if (!s.ok()) return Fail("EstimateStream", s);
  std::sort(latencies.begin(), latencies.end());
  auto pct = [&](double p) {
    return latencies.empty() ? 0.0 : 1000 * latencies[std::min(latencies.size() - 1, static_cast<size_t>(p * (latencies.size() - 1) + 0.5))];
  };
  std::printf("stream: %zu frames in %.2f s, %.2f frames/s, %d errors\n", latencies.size(), elapsed,
              latencies.size() / elapsed, errors);
  std::printf("latency ms (send to response): p50 %.2f  p90 %.2f  p99 %.2f\n", pct(0.5), pct(0.9), pct(0.99));
  return errors == 0 && latencies.size() == total ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"scat-client: talk to scat-serve"};
  app.require_subcommand(1);
  app.fallthrough();  // --server and --timeout may follow the sub-command
  ClientOptions opts;
  app.add_option("--server", opts.server, "host:port of scat-serve, or a gRPC target (dns:///name:port, ipv4:a:p,b:q)")
      ->capture_default_str();
  app.add_option("--lb", opts.load_balancing, "load balancing over the target's addresses: pick_first | round_robin")
      ->check(CLI::IsMember({"pick_first", "round_robin"}));
  app.add_option("--timeout", opts.timeout_seconds, "deadline of each call, seconds")->capture_default_str();
  std::string token_file, tls_ca, tls_cert, tls_key;
  app.add_option("--token-file", token_file, "file with the server's bearer token");
  app.add_flag("--tls", opts.use_tls, "TLS with the system's root certificates");
  app.add_option("--tls-ca", tls_ca, "PEM CA of the server's certificate (TLS on)");
  app.add_option("--tls-cert", tls_cert, "PEM client certificate (mutual TLS)");
  app.add_option("--tls-key", tls_key, "PEM private key of --tls-cert");
  app.add_option("--tls-server-name", opts.tls_server_name, "name to check the server's certificate against");

  auto* health = app.add_subcommand("health", "exit 0 only when the server is ready");
  auto* info = app.add_subcommand("info", "print the model's metadata");

  auto* estimate = app.add_subcommand("estimate", "depth for an image or a folder of images");
  std::string input, output, formats = "png16";
  float scale = 1;
  estimate->add_option("--input", input, "image or folder")->required();
  estimate->add_option("--output", output, "output folder")->required();
  estimate->add_option("--format", formats, "png16 (<name>_depth.png), npy (<name>.npy), color (<name>_color.png)")
      ->capture_default_str();
  estimate->add_option("--scale", scale, "output size relative to the frame, (0, 1]")->capture_default_str();

  auto* stress = app.add_subcommand("stress", "robustness stress test of one frame");
  std::string gt, corruptions = "all", severities;
  uint32_t seed = 42;
  stress->add_option("--input", input, "image")->required();
  stress->add_option("--ground-truth", gt, "uint16 depth PNG (metres x 256) at the frame's size");
  stress->add_option("--corruptions", corruptions, "comma-separated names or all")->capture_default_str();
  stress->add_option("--severities", severities, "comma-separated 1-5 (default all)");
  stress->add_option("--seed", seed, "corruption seed")->capture_default_str();

  auto* bench = app.add_subcommand("bench", "closed-loop load: throughput and latency percentiles");
  std::string synthetic;
  int concurrency = 1;
  double seconds = 10;
  int64_t requests = 0;
  bench->add_option("--input", input, "image to send");
  bench->add_option("--synthetic", synthetic, "send a random raw WxH frame instead, e.g. 640x192");
  bench->add_option("--concurrency", concurrency, "calls in flight")->capture_default_str();
  bench->add_option("--seconds", seconds, "stop after this long")->capture_default_str();
  bench->add_option("--requests", requests, "stop after this many calls (0 = no limit)")->capture_default_str();

  auto* stream = app.add_subcommand("stream", "a folder of frames as one EstimateStream: fps and latency");
  int repeat = 1;
  stream->add_option("--input", input, "image or folder (frames in name order)")->required();
  stream->add_option("--output", output, "write <name>_depth.png here (first pass only)");
  stream->add_option("--repeat", repeat, "send the frames this many times")->capture_default_str();

  auto* probe = app.add_subcommand("probe", "the latest live robustness probe result");

  auto* reload = app.add_subcommand("reload", "ask the server to load a checkpoint from its model directory");
  std::string checkpoint;
  reload->add_option("--checkpoint", checkpoint, "file in the model directory (default: the current one)");

  CLI11_PARSE(app, argc, argv);
  if (concurrency < 1 || seconds <= 0) {
    std::fprintf(stderr, "scat-client: --concurrency and --seconds must be positive\n");
    return 2;
  }
  if (!token_file.empty()) {
    if (!ReadFileBytes(token_file, &opts.bearer_token)) {
      std::fprintf(stderr, "scat-client: cannot read %s\n", token_file.c_str());
      return 2;
    }
    while (!opts.bearer_token.empty() && std::isspace(static_cast<unsigned char>(opts.bearer_token.back())))
      opts.bearer_token.pop_back();
  }
  if (std::string err; !LoadTlsFiles(tls_ca, tls_cert, tls_key, &opts, &err)) {
    std::fprintf(stderr, "scat-client: %s\n", err.c_str());
    return 2;
  }
  DepthClient client(opts);
  if (*health) return HealthCmd(client);
  if (*info) return Info(client);
  if (*estimate) return Estimate(client, input, output, formats, scale);
  if (*stress) return Stress(client, input, gt, corruptions, severities, seed);
  if (*stream) return Stream(client, input, output, repeat);
  if (*probe) {
    pb::GetProbeResultsResponse r;
    grpc::Status s = client.GetProbeResults(&r);
    if (!s.ok()) return Fail("GetProbeResults", s);
    std::printf("probe run %llu finished %s over %u canary frame(s)\n", static_cast<unsigned long long>(r.run()),
                r.finished_at().c_str(), r.canary_frames());
    PrintReport(r.report());
    return 0;
  }
  if (*bench) return Bench(client, input, synthetic, concurrency, seconds, requests);
  if (*reload) {
    pb::ReloadModelResponse r;
    grpc::Status s = client.ReloadModel(checkpoint, &r);
    if (!s.ok()) return Fail("ReloadModel", s);
    std::printf("serving %s version %s (was %s version %s), loaded in %.3f s\n", r.current().model_id().c_str(),
                r.current().version().c_str(), r.previous().model_id().c_str(), r.previous().version().c_str(),
                r.load_seconds());
    return 0;
  }
  return 2;
}
