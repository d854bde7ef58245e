// Shared by the server tests: a fake DepthModel that can hold its forward pass (to fill
// queues deterministically, without sleeping), real tiny checkpoints, and an in-process
// scat-serve on a free loopback port with stubs to talk to it.
#pragma once

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/checkpoint/model_checkpoint.h"
#include "core/estimator/depth_estimator.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "scatdepth/v1/depth_service.grpc.pb.h"
#include "server/depth_server.h"
#include "tests/test_util.h"

namespace scat::serve::testing {

namespace pb = ::scatdepth::v1;

// What FakeDepthModel::Predict does wrong when asked to (SetFault): throw a LibTorch error,
// run out of memory, return maps with no pixels (Postprocess then throws inside LibTorch),
// or return one map more than the batch had frames.
enum class Fault { kNone, kThrow, kOutOfMemory, kEmptyMaps, kWrongBatch };

// Disparity `value` everywhere; with Hold(), Predict blocks until Release().
class FakeDepthModel : public DepthModel {
 public:
  explicit FakeDepthModel(float value = 0.5f, int width = 128, int height = 64) : value_(value) {
    meta_.architecture.width = width;
    meta_.architecture.height = height;
    meta_.training_mode = "fake";
    meta_.weights_sha256 = "fa4efa4efa4efa4e";
  }
  StatusOr<torch::Tensor> Predict(const torch::Tensor& images) const override {
    std::unique_lock<std::mutex> lock(mu_);
    batch_sizes_.push_back(images.size(0));
    first_values_.push_back(images.flatten()[0].item<float>());
    ++entered_;
    cv_.notify_all();
    cv_.wait(lock, [&] { return !held_; });
    const int64_t b = images.size(0);
    if (entered_ > fault_from_call_) {
      switch (fault_) {
        case Fault::kNone: break;
        case Fault::kThrow: TORCH_CHECK(false, "injected fault"); break;
        case Fault::kOutOfMemory: throw std::bad_alloc();
        case Fault::kEmptyMaps: return torch::zeros({b, 1, 0, 0});
        case Fault::kWrongBatch: return torch::full({b + 1, 1, images.size(2), images.size(3)}, value_);
      }
    }
    return torch::full({b, 1, images.size(2), images.size(3)}, value_);
  }
  // From Predict call number `from_call` on (0-based, counting every call so far), `fault`.
  void SetFault(Fault fault, int from_call = 0) {
    std::lock_guard<std::mutex> lock(mu_);
    fault_ = fault;
    fault_from_call_ = from_call;
  }
  const CheckpointMetadata& metadata() const override { return meta_; }
  torch::Device device() const override { return torch::kCPU; }

  void Hold() {
    std::lock_guard<std::mutex> lock(mu_);
    held_ = true;
  }
  void Release() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      held_ = false;
    }
    cv_.notify_all();
  }
  // Blocks until Predict has been entered `n` times in total.
  void WaitEntered(int n) const {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return entered_ >= n; });
  }
  std::vector<int64_t> batch_sizes() const {
    std::lock_guard<std::mutex> lock(mu_);
    return batch_sizes_;
  }
  // The first input value of each batch, in the order the batches ran.
  std::vector<float> first_values() const {
    std::lock_guard<std::mutex> lock(mu_);
    return first_values_;
  }

 private:
  float value_;
  CheckpointMetadata meta_;
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  mutable bool held_ = false;
  mutable int entered_ = 0;
  Fault fault_ = Fault::kNone;
  int fault_from_call_ = 0;
  mutable std::vector<int64_t> batch_sizes_;
  mutable std::vector<float> first_values_;
};

// depth of a constant sigmoid disparity d with the default 0.1-100 m range.
inline double DepthOfDisparity(double d) { return 1.0 / (1.0 / 100 + (1.0 / 0.1 - 1.0 / 100) * d); }

inline std::shared_ptr<const LoadedModel> FakeLoadedModel(std::shared_ptr<FakeDepthModel> model) {
  auto lm = std::make_shared<LoadedModel>();
  lm->estimator = std::shared_ptr<const DepthEstimator>(DepthEstimator::Create(model).value());
  lm->path = "fake.ckpt";
  lm->identity = IdentityOf("fake.ckpt", model->metadata());
  return lm;
}

// A loader that serves `model` for every path.
inline EstimatorLoader FakeLoader(std::shared_ptr<FakeDepthModel> model) {
  return [model](const std::string&) -> StatusOr<std::shared_ptr<const DepthEstimator>> {
    return std::shared_ptr<const DepthEstimator>(DepthEstimator::Create(model).value());
  };
}

// A real untrained ResNet-18 checkpoint at 128x64.
inline void WriteTinyCheckpoint(const std::string& path, uint64_t seed) {
  torch::manual_seed(seed);
  Architecture arch;
  arch.width = 128;
  arch.height = 64;
  DepthNet net(arch);
  CheckpointMetadata meta;
  meta.architecture = arch;
  meta.training_mode = "init";
  ASSERT_TRUE(SaveModel(path, meta, net, PoseNet(nullptr)).ok());
}

// Options for an in-process server: loopback, free ports, metrics in-process only.
inline ServerOptions TestOptions(const std::string& model_path = "fake.ckpt") {
  ServerOptions o;
  o.model_path = model_path;
  o.host = "127.0.0.1";
  o.port = 0;
  o.metrics_host = "127.0.0.1";
  o.metrics_port = -1;
  o.warmup_runs = 1;
  o.drain_grace_seconds = 5;
  return o;
}

inline std::shared_ptr<grpc::Channel> Connect(const DepthServer& server) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(server.port()), grpc::InsecureChannelCredentials(),
                                   args);
}

// A raw BGR frame of width x height filled with `value`.
inline pb::EstimateRequest RawRequest(int width, int height, uint8_t value = 128) {
  pb::EstimateRequest r;
  auto* raw = r.mutable_image()->mutable_raw();
  raw->set_width(width);
  raw->set_height(height);
  raw->set_format(pb::PIXEL_FORMAT_BGR8);
  raw->set_data(std::string(static_cast<size_t>(width) * height * 3, static_cast<char>(value)));
  return r;
}

inline std::unique_ptr<grpc::ClientContext> Ctx(double seconds = 30) {
  auto c = std::make_unique<grpc::ClientContext>();
  c->set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(1000 * seconds)));
  return c;
}

// The value of one sample line of the exposition ("name{labels} value"); -1 when absent.
inline double MetricValue(const std::string& text, const std::string& series) {
  const std::string key = series + " ";
  size_t pos = 0;
  while ((pos = text.find(key, pos)) != std::string::npos) {
    if (pos == 0 || text[pos - 1] == '\n') return std::stod(text.substr(pos + key.size()));
    pos += key.size();
  }
  return -1;
}

// Every line the default logger writes from construction to Stop(), at trace level (for
// tests that no secret is logged); Stop() (or the destructor) restores the level and sinks.
class CapturedLog {
 public:
  CapturedLog()
      : sink_(std::make_shared<spdlog::sinks::ostream_sink_mt>(text_)),
        logger_(spdlog::default_logger()),
        level_(logger_->level()) {
    logger_->sinks().push_back(sink_);
    logger_->set_level(spdlog::level::trace);
  }
  ~CapturedLog() { (void)Stop(); }
  std::string Stop() {
    if (!stopped_) {
      logger_->flush();
      logger_->sinks().pop_back();
      logger_->set_level(level_);
      stopped_ = true;
    }
    return text_.str();
  }

 private:
  std::ostringstream text_;
  std::shared_ptr<spdlog::sinks::ostream_sink_mt> sink_;
  std::shared_ptr<spdlog::logger> logger_;
  spdlog::level::level_enum level_;
  bool stopped_ = false;
};

// Polls `cond` until it holds or ~20 s pass (for effects that land after an RPC returned,
// e.g. a handler still finishing server-side). Returns whether it held.
template <typename F>
bool Eventually(F cond) {
  for (int i = 0; i < 2000; ++i) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return cond();
}

}  // namespace scat::serve::testing
