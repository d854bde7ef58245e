// bench-serve: scat-serve end to end, against the in-process forward time of the same model
// measured in the same run (docs/benchmarks.md, docs/server.md).
//
//   1. forward: DepthModel::Predict of one 640x192 frame in this process (before and after
//      the load phases; their mean is the reference F).
//   2. closed loop, concurrency 1, 4, 16 over loopback gRPC (raw BGR frames, float32 depth
//      back): p50 / p99, throughput; ratios p50(c=1) / F - 1 (server overhead) and
//      throughput(c=16) x F (the target is >= 0.95).
//   2b. one StressTest of the frame over all 18 x 5 cases, against 91 x F (target <= 1.2).
//   3. overload: open loop at 4x the measured capacity for --overload-seconds; counts of OK
//      and RESOURCE_EXHAUSTED, the live queue's largest depth, and this process's RSS each
//      second (server and client share the process; the client's part is small and
//      constant): the largest RSS of the last half against that of the first quarter.
//   3b. soak (--soak-seconds, default 0 = skipped): closed loop at concurrency 16 (at
//      capacity) for that long, RSS sampled each second: errors (the goal is none) and the
//      same RSS ratio as the overload's.
//   4. live probe: latency with the probe off and on (alternating, --repeat times), closed
//      loop at concurrency 1 and open loop at --paced-load x capacity (periodic frames, like
//      a camera), p50 / p99 and the probe frames that ran in each window. These phases use
//      max_batch_size 1, so that a forward pass is one frame and probe frames can be counted
//      (batches - live frames).
//
//   bench-serve [--model M.ckpt] [--seconds 20] [--overload-seconds 120] [--quick]
//               [--torch-threads 0] [--probe-interval 2] [--paced-load 0.3] [--repeat 2]
//               [--max-batch-size 0] [--soak-seconds 0]
//
// Without --model an untrained DepthNet-R18 at 640x192 is made (weights do not change speed).
#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <numeric>
#include <thread>
#include <vector>

#include "bench/bench_clock.h"
#include "core/checkpoint/model_checkpoint.h"
#include "core/util/allocator.h"
#include "core/util/threads.h"
#include "scatdepth/v1/depth_service.grpc.pb.h"
#include "server/depth_server.h"

using namespace scat;
using namespace scat::serve;
using bench::Clock;
using bench::Seconds;
namespace fs = std::filesystem;
namespace pb = ::scatdepth::v1;

namespace {

constexpr int kWidth = 640, kHeight = 192;

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * v.size()));
  return v[i];
}

double RssMiB() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

double LoadAverage() {
  std::ifstream f("/proc/loadavg");
  double l = 0;
  f >> l;
  return l;
}

// One sample line's value in the exposition ("name{labels} value"), 0 when absent.
double Metric(const std::string& text, const std::string& series) {
  const std::string key = "\n" + series + " ";
  const size_t pos = text.find(key);
  return pos == std::string::npos ? 0 : std::stod(text.substr(pos + key.size()));
}

pb::EstimateRequest Frame() {
  cv::Mat img(kHeight, kWidth, CV_8UC3);
  cv::randu(img, 0, 255);
  pb::EstimateRequest r;
  auto* raw = r.mutable_image()->mutable_raw();
  raw->set_width(kWidth);
  raw->set_height(kHeight);
  raw->set_format(pb::PIXEL_FORMAT_BGR8);
  raw->set_data(std::string(reinterpret_cast<const char*>(img.data), img.total() * 3));
  r.mutable_options()->set_output_format(pb::OUTPUT_FORMAT_FLOAT32);
  return r;
}

struct Load {
  std::vector<double> latency;  // seconds, successful calls
  int ok = 0, rejected = 0, other = 0;
  double seconds = 0;
  double server_inference = 0;  // sum over OK calls
  std::vector<double> inference;  // per OK call: the server's forward time of its batch
  std::string first_error;
  void Add(const grpc::Status& s, double lat, const pb::EstimateResponse& resp) {
    if (s.ok()) {
      ++ok;
      latency.push_back(lat);
      server_inference += resp.timings().inference_seconds();
      inference.push_back(resp.timings().inference_seconds());
    } else if (s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      ++rejected;
    } else {
      if (other++ == 0) first_error = s.error_message();
    }
  }
  void Merge(const Load& o) {
    latency.insert(latency.end(), o.latency.begin(), o.latency.end());
    inference.insert(inference.end(), o.inference.begin(), o.inference.end());
    ok += o.ok;
    rejected += o.rejected;
    other += o.other;
    server_inference += o.server_inference;
    if (first_error.empty()) first_error = o.first_error;
  }
};

std::unique_ptr<pb::DepthService::Stub> Stub(const DepthServer& s) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  return pb::DepthService::NewStub(
      grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(s.port()), grpc::InsecureChannelCredentials(), args));
}

// One StressTest of `image` over all 18 corruptions x 5 severities: wall seconds and the
// number of cases in the report (0 when the call failed).
std::pair<double, int> StressSeconds(pb::DepthService::Stub& stub, const pb::Image& image) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::minutes(10));
  pb::StressTestRequest req;
  *req.mutable_image() = image;
  const auto t0 = Clock::now();
  auto reader = stub.StressTest(&ctx, req);
  pb::StressTestResponse resp;
  int cases = 0;
  while (reader->Read(&resp))
    if (resp.has_report()) cases = resp.report().cases_size();
  const grpc::Status s = reader->Finish();
  const double seconds = Seconds(t0);
  if (!s.ok()) std::fprintf(stderr, "StressTest: %s\n", s.error_message().c_str());
  return {seconds, s.ok() ? cases : 0};
}

Load ClosedLoop(pb::DepthService::Stub& stub, const pb::EstimateRequest& req, int concurrency, double seconds) {
  std::vector<Load> per(concurrency);
  std::vector<std::thread> threads;
  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  for (int i = 0; i < concurrency; ++i)
    threads.emplace_back([&, i] {
      while (Clock::now() < end) {
        grpc::ClientContext ctx;
        ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
        pb::EstimateResponse resp;
        const auto t0 = Clock::now();
        grpc::Status s = stub.Estimate(&ctx, req, &resp);
        per[i].Add(s, Seconds(t0), resp);
      }
    });
  for (auto& t : threads) t.join();
  Load all;
  for (auto& p : per) all.Merge(p);
  all.seconds = Seconds(start);
  return all;
}

// The first seconds of a load phase fill the queue and the allocator's pools: growth is the
// last half's largest RSS sample against the first quarter's. Returns {first, last}.
std::pair<double, double> RssGrowth(const std::vector<double>& rss) {
  const size_t quarter = std::max<size_t>(1, rss.size() / 4), half = rss.size() / 2;
  return {*std::max_element(rss.begin(), rss.begin() + quarter), *std::max_element(rss.begin() + half, rss.end())};
}

// Open loop: one call every 1/rate s whatever the answers; `tick` runs once a second.
Load OpenLoop(pb::DepthService::Stub& stub, const pb::EstimateRequest& req, double rate, double seconds,
              const std::function<void()>& tick = {}) {
  struct Call {
    grpc::ClientContext ctx;
    pb::EstimateResponse resp;
    grpc::Status status;
    Clock::time_point sent;
    std::unique_ptr<grpc::ClientAsyncResponseReader<pb::EstimateResponse>> reader;
  };
  grpc::CompletionQueue cq;
  Load load;
  std::atomic<int> outstanding{0};
  std::thread receiver([&] {
    void* tag;
    bool ok;
    while (cq.Next(&tag, &ok)) {
      std::unique_ptr<Call> c(static_cast<Call*>(tag));
      load.Add(c->status, Seconds(c->sent), c->resp);
      --outstanding;
    }
  });
  const auto start = Clock::now();
  auto next_tick = start + std::chrono::seconds(1);
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
  for (int64_t k = 0;; ++k) {
    const auto at = start + k * period;
    if (std::chrono::duration<double>(at - start).count() >= seconds) break;
    std::this_thread::sleep_until(at);
    if (tick && Clock::now() >= next_tick) {
      tick();
      next_tick += std::chrono::seconds(1);
    }
    auto* c = new Call;
    c->ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    c->sent = Clock::now();
    c->reader = stub.AsyncEstimate(&c->ctx, req, &cq);
    ++outstanding;
    c->reader->Finish(&c->resp, &c->status, c);
  }
  while (outstanding > 0) {
    if (tick && Clock::now() >= next_tick) {
      tick();
      next_tick += std::chrono::seconds(1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  load.seconds = Seconds(start);
  cq.Shutdown();
  receiver.join();
  return load;
}

double ForwardSeconds(DepthServer& s, int runs) {
  const auto model = s.models().Current();
  auto input = torch::rand({1, 3, model->estimator->input_height(), model->estimator->input_width()});
  for (int i = 0; i < 3; ++i) (void)model->estimator->model().Predict(input);  // this thread's first passes are slow
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = Clock::now();
    (void)model->estimator->model().Predict(input);
    t.push_back(Seconds(t0));
  }
  return Percentile(t, 0.5);
}

void PrintLoad(const char* name, const Load& l) {
  std::printf("%-28s n=%-5d ok=%-5d rejected=%-6d other=%-3d %7.2f frames/s  p50 %8.1f ms  p99 %8.1f ms  "
              "server inference p50 %7.1f ms\n",
              name, l.ok + l.rejected + l.other, l.ok, l.rejected, l.other, l.ok / l.seconds,
              1000 * Percentile(l.latency, 0.5), 1000 * Percentile(l.latency, 0.99),
              1000 * Percentile(l.inference, 0.5));
  if (l.other) std::printf("    first other error: %s\n", l.first_error.c_str());
}

int g_max_batch_size = 0;  // --max-batch-size; 0 keeps the server's default

ServerOptions Options(const std::string& model) {
  ServerOptions o;
  if (g_max_batch_size > 0) o.batching.max_batch_size = g_max_batch_size;
  o.model_path = model;
  o.host = "127.0.0.1";
  o.port = 0;
  o.metrics_port = -1;
  o.warmup_runs = 2;
  return o;
}

// Probe frames run so far: forward passes minus those of live frames (batches of one each
// for the probe; live batches are counted from the batch-size histogram).
double ProbeFrames(DepthServer& s, double live_batches) {
  const std::string text = s.metrics().Text();
  return Metric(text, "scat_batch_size_count") - live_batches;
}

}  // namespace

int main(int argc, char** argv) {
  std::printf("%s\n", scat::ConfigureAllocator().c_str());
  CLI::App app{"bench-serve: scat-serve end to end vs the in-process forward time"};
  std::string model;
  double seconds = 20, overload_seconds = 120, probe_interval = 2, paced_load = 0.3, soak_seconds = 0;
  int torch_threads = 0, repeat = 2;
  bool quick = false;
  app.add_option("--model", model, "checkpoint (default: an untrained R18 at 640x192)");
  app.add_option("--seconds", seconds, "length of each latency phase")->capture_default_str();
  app.add_option("--overload-seconds", overload_seconds, "length of the 4x overload")->capture_default_str();
  app.add_option("--soak-seconds", soak_seconds, "length of the soak at capacity (0: no soak)")->capture_default_str();
  app.add_flag("--quick", quick, "short phases: --seconds 8 --overload-seconds 20");
  app.add_option("--torch-threads", torch_threads, "LibTorch threads (0 = every core)")->capture_default_str();
  app.add_option("--probe-interval", probe_interval, "probe interval in the probe phases, s")->capture_default_str();
  app.add_option("--paced-load", paced_load, "open-loop load of the paced probe phases, x capacity")
      ->capture_default_str();
  app.add_option("--repeat", repeat, "probe off / on phase pairs")->capture_default_str();
  app.add_option("--max-batch-size", g_max_batch_size,
                 "server max_batch_size in the latency and overload phases (0: the server's default)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress shows when redirected to a file
  if (quick) {
    seconds = 8;
    overload_seconds = 20;
  }
  spdlog::set_level(spdlog::level::warn);
  const int threads = ConfigureTorchThreads(torch_threads);
  const fs::path tmp = fs::temp_directory_path() / ("bench_serve_" + std::to_string(::getpid()));
  fs::create_directories(tmp / "canaries");
  if (model.empty()) {
    model = (tmp / "r18_640x192.ckpt").string();
    torch::manual_seed(0);
    Architecture arch;
    arch.width = kWidth;
    arch.height = kHeight;
    DepthNet net(arch);
    CheckpointMetadata meta;
    meta.architecture = arch;
    meta.training_mode = "init";
    if (Status s = SaveModel(model, meta, net, PoseNet(nullptr)); !s.ok()) {
      std::fprintf(stderr, "%s\n", s.ToString().c_str());
      return 1;
    }
  }
  std::printf("bench-serve: %s, %d LibTorch threads, %u hardware threads, load average %.2f at start\n",
              model.c_str(), threads, std::thread::hardware_concurrency(), LoadAverage());
  const pb::EstimateRequest req = Frame();

  auto server = DepthServer::Create(Options(model)).value();
  if (Status s = server->LoadInitialModel(); !s.ok()) {
    std::fprintf(stderr, "%s\n", s.ToString().c_str());
    return 1;
  }
  auto stub = Stub(*server);
  const double f_before = ForwardSeconds(*server, 10);
  std::printf("in-process forward (median of 10): %.1f ms\n", 1000 * f_before);

  Load c1 = ClosedLoop(*stub, req, 1, seconds);
  PrintLoad("closed loop c=1", c1);
  Load c4 = ClosedLoop(*stub, req, 4, seconds);
  PrintLoad("closed loop c=4", c4);
  Load c16 = ClosedLoop(*stub, req, 16, seconds);
  PrintLoad("closed loop c=16", c16);
  const double f_after = ForwardSeconds(*server, 10);
  // The smaller of the two: a forward pass cannot take less than its best measurement here,
  // and the first one has been seen ~9x slower than the server's own passes (unexplained).
  const double f = std::min(f_before, f_after);
  std::printf("in-process forward after: %.1f ms; reference F = %.1f ms\n", 1000 * f_after, 1000 * f);
  std::printf("RATIO p50(c=1) / F - 1 = %+.3f (target <= 0.10); p50(c=1) / server inference p50 - 1 = %+.3f\n",
              Percentile(c1.latency, 0.5) / f - 1, Percentile(c1.latency, 0.5) / Percentile(c1.inference, 0.5) - 1);
  const double thr16 = c16.ok / c16.seconds;
  std::printf("RATIO throughput(c=16) x F = %.3f (target >= 0.95)\n", thr16 * f);

  // A full StressTest (90 cases + the clean pass) against 91 forward passes.
  const auto [stress_s, stress_cases] = StressSeconds(*stub, req.image());
  std::printf("StressTest: %d cases in %.2f s (91 x F = %.2f s)\n", stress_cases, stress_s, 91 * f);
  std::printf("RATIO StressTest(90 cases) / (91 x F) = %.3f (target <= 1.2)\n", stress_s / (91 * f));

  // Overload at 4x capacity.
  const double capacity = std::max(thr16, c1.ok / c1.seconds);
  std::vector<double> rss;
  int max_queue = 0;
  rss.push_back(RssMiB());
  Load over = OpenLoop(*stub, req, 4 * capacity, overload_seconds, [&] {
    rss.push_back(RssMiB());
    max_queue = std::max(max_queue, server->batcher().queue_depth(Priority::kLive));
  });
  rss.push_back(RssMiB());
  PrintLoad("overload 4x capacity", over);
  const auto [rss_first, rss_last] = RssGrowth(rss);
  std::printf("overload: %.1f s at %.2f frames/s offered; rejected %.1f%%; live queue max %d (limit %d)\n",
              over.seconds, 4 * capacity, 100.0 * over.rejected / std::max(1, over.ok + over.rejected + over.other),
              max_queue, server->options().batching.max_queue_size);
  std::printf("RSS MiB (%zu samples): before %.1f, first-quarter max %.1f, last-half max %.1f, end %.1f\n",
              rss.size(), rss.front(), rss_first, rss_last, rss.back());
  std::printf("RATIO RSS last-half max / first-quarter max = %.3f (target <= 1.10)\n", rss_last / rss_first);

  if (soak_seconds > 0) {
    std::vector<double> soak_rss{RssMiB()};
    std::atomic<bool> done{false};
    std::thread sampler([&] {
      while (!done) {
        for (int i = 0; i < 10 && !done; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        soak_rss.push_back(RssMiB());
      }
    });
    const Load soak = ClosedLoop(*stub, req, 16, soak_seconds);
    done = true;
    sampler.join();
    PrintLoad("soak c=16", soak);
    const auto [soak_first, soak_last] = RssGrowth(soak_rss);
    std::printf("soak: %.0f s, %d OK, %d rejected, %d other errors%s%s\n", soak.seconds, soak.ok, soak.rejected,
                soak.other, soak.other ? "; first: " : "", soak.first_error.c_str());
    std::printf("RSS MiB (%zu samples): start %.1f, first-quarter max %.1f, last-half max %.1f, end %.1f\n",
                soak_rss.size(), soak_rss.front(), soak_first, soak_last, soak_rss.back());
    std::printf("RATIO soak RSS last-half max / first-quarter max = %.3f (target <= 1.10); errors %d (target 0)\n",
                soak_last / soak_first, soak.rejected + soak.other);
  }
  server->Shutdown();
  server.reset();

  // Live probe off vs on.
  for (int i = 0; i < 2; ++i) {
    cv::Mat img(kHeight, kWidth, CV_8UC3);
    cv::randu(img, 0, 255);
    cv::GaussianBlur(img, img, cv::Size(9, 9), 3);
    cv::imwrite((tmp / "canaries" / ("c" + std::to_string(i) + ".png")).string(), img);
  }
  const double paced_rate = paced_load * capacity;
  struct Phase {
    Load closed, paced;
    double probe_frames_closed = 0, probe_frames_paced = 0;
  };
  auto run_phase = [&](bool probe) {
    ServerOptions o = Options(model);
    o.batching.max_batch_size = 1;
    if (probe) {
      o.probe.interval_seconds = probe_interval;
      o.probe.canary_dir = (tmp / "canaries").string();
    }
    auto s = DepthServer::Create(o).value();
    (void)s->LoadInitialModel();
    auto st = Stub(*s);
    Phase ph;
    double before = ProbeFrames(*s, 0);
    ph.closed = ClosedLoop(*st, req, 1, seconds);
    ph.probe_frames_closed = ProbeFrames(*s, ph.closed.ok) - before;
    before = ProbeFrames(*s, ph.closed.ok);
    ph.paced = OpenLoop(*st, req, paced_rate, seconds);
    ph.probe_frames_paced = ProbeFrames(*s, ph.closed.ok + ph.paced.ok) - before;
    s->Shutdown();
    return ph;
  };
  std::printf("probe phases: interval %.1f s, 2 canary frames 640x192, 4 corruptions x 3 severities; paced %.2f "
              "frames/s (%.2f x capacity)\n",
              probe_interval, paced_rate, paced_load);
  Phase off, on;  // pooled over the repeats
  for (int r = 0; r < repeat; ++r) {
    for (bool probe : {false, true}) {
      Phase ph = run_phase(probe);
      char name[64];
      std::snprintf(name, sizeof name, "c=1, probe %s #%d", probe ? "on" : "off", r + 1);
      PrintLoad(name, ph.closed);
      std::snprintf(name, sizeof name, "paced, probe %s #%d", probe ? "on" : "off", r + 1);
      PrintLoad(name, ph.paced);
      std::printf("    probe frames run: c=1 window %.0f, paced window %.0f\n", ph.probe_frames_closed,
                  ph.probe_frames_paced);
      Phase& pool = probe ? on : off;
      pool.closed.Merge(ph.closed);
      pool.closed.seconds += ph.closed.seconds;
      pool.paced.Merge(ph.paced);
      pool.paced.seconds += ph.paced.seconds;
      pool.probe_frames_closed += ph.probe_frames_closed;
      pool.probe_frames_paced += ph.probe_frames_paced;
    }
  }
  if (repeat <= 0) {
    std::printf("probe phases skipped (--repeat 0)\n");
    fs::remove_all(tmp);
    return 0;
  }
  PrintLoad("pooled c=1, probe off", off.closed);
  PrintLoad("pooled c=1, probe on", on.closed);
  PrintLoad("pooled paced, probe off", off.paced);
  PrintLoad("pooled paced, probe on", on.paced);
  std::printf("probe frames run with the probe on: c=1 %.0f, paced %.0f\n", on.probe_frames_closed,
              on.probe_frames_paced);
  std::printf("RATIO p99 probe on / off, c=1: %.3f; paced: %.3f (target <= 1.10)\n",
              Percentile(on.closed.latency, 0.99) / Percentile(off.closed.latency, 0.99),
              Percentile(on.paced.latency, 0.99) / Percentile(off.paced.latency, 0.99));
  std::printf("RATIO p50 probe on / off, c=1: %.3f; paced: %.3f\n",
              Percentile(on.closed.latency, 0.5) / Percentile(off.closed.latency, 0.5),
              Percentile(on.paced.latency, 0.5) / Percentile(off.paced.latency, 0.5));
  std::printf("load average at end %.2f\n", LoadAverage());
  fs::remove_all(tmp);
  return 0;
}
