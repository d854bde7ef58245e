// MetricsReporter: every Prometheus metric of the server, behind named calls.
//
// Handlers, the batcher and the model manager call RequestDone(), BatchRan() ... and never
// touch the registry. The registry can be served over HTTP (MetricsExposer) and read back
// in-process (Text(), for tests and the admin path). Names follow Prometheus conventions:
// base units (_seconds), _total on counters; the full list is in docs/server.md.
//
// Thread-safety: every method may be called from any thread.
#pragma once

#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/util/status.h"
#include "server/engine/engine_metrics.h"
#include "server/stress/stress_test.h"

namespace scat::serve {

class MetricsReporter : public EngineMetrics {
 public:
  MetricsReporter();

  // One finished RPC: scat_requests_total{method,code} and, for every code,
  // scat_request_duration_seconds{method}. `code` is the gRPC name ("OK", "UNAUTHENTICATED").
  void RequestDone(const std::string& method, const std::string& code, double seconds);
  // EngineMetrics: scat_queue_wait_seconds, scat_inference_seconds and scat_batch_size,
  // scat_queue_depth{priority}, scat_model_info / scat_model_load_seconds, scat_reloads_total.
  void QueueWait(double seconds) override;
  void BatchRan(int batch_size, double seconds) override;
  void SetQueueDepth(const std::string& priority, int depth) override;
  // RPCs being handled now.
  void InflightAdd(int delta);
  void ModelServing(const ModelIdentity& id, double load_seconds) override;
  void ReloadDone(bool ok) override;
  // A finished StressTest, by status code.
  void StressTestDone(const std::string& code);
  // 1 when ready (loaded, warmed up, not draining).
  void SetReady(bool ready);
  // A finished live probe run: scat_probe_mrr_ratio, scat_probe_mce_ratio,
  // scat_probe_rr_ratio{corruption}, scat_probe_ce_ratio{corruption} (fractions: mRR 84.46
  // is 0.8446), its duration, frames and finish time; scat_probe_runs_total{result="OK"}.
  void ProbeDone(const StressTestResult& result, double finished_unix_seconds, int canary_frames);
  // A failed probe run: scat_probe_runs_total{result=code}; the gauges keep the last success.
  void ProbeFailed(const std::string& code);

  std::shared_ptr<prometheus::Registry> registry() const { return registry_; }
  // The Prometheus text exposition of every metric (what /metrics serves).
  std::string Text() const;

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Family<prometheus::Counter>& requests_;
  prometheus::Family<prometheus::Histogram>& request_seconds_;
  prometheus::Histogram& queue_seconds_;
  prometheus::Histogram& inference_seconds_;
  prometheus::Histogram& batch_size_;
  prometheus::Family<prometheus::Gauge>& queue_depth_;
  prometheus::Gauge& inflight_;
  prometheus::Family<prometheus::Gauge>& model_info_;
  prometheus::Gauge& model_load_seconds_;
  prometheus::Family<prometheus::Counter>& reloads_;
  prometheus::Family<prometheus::Counter>& stress_tests_;
  prometheus::Gauge& ready_;
  prometheus::Gauge& probe_mrr_;
  prometheus::Gauge& probe_mce_;
  prometheus::Family<prometheus::Gauge>& probe_rr_;
  prometheus::Family<prometheus::Gauge>& probe_ce_;
  prometheus::Gauge& probe_seconds_;
  prometheus::Gauge& probe_frames_;
  prometheus::Gauge& probe_finished_;
  prometheus::Family<prometheus::Counter>& probe_runs_;
  std::mutex mu_;
  std::map<std::string, prometheus::Histogram*> request_seconds_by_method_;  // guarded by mu_
  prometheus::Gauge* model_info_current_ = nullptr;  // guarded by mu_
};

}  // namespace scat::serve
