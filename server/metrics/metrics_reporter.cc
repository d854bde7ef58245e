#include "server/metrics/metrics_reporter.h"

#include <prometheus/text_serializer.h>

namespace scat::serve {
namespace {

// 100 µs .. ~26 s, x2 per bucket: covers a queue wait of nothing up to an overloaded server.
prometheus::Histogram::BucketBoundaries LatencyBuckets() {
  prometheus::Histogram::BucketBoundaries b;
  for (double v = 1e-4; v < 30; v *= 2) b.push_back(v);
  return b;
}

}  // namespace

MetricsReporter::MetricsReporter()
    : registry_(std::make_shared<prometheus::Registry>()),
      requests_(prometheus::BuildCounter()
                    .Name("scat_requests_total")
                    .Help("Finished RPCs by method and gRPC status code")
                    .Register(*registry_)),
      request_seconds_(prometheus::BuildHistogram()
                           .Name("scat_request_duration_seconds")
                           .Help("End-to-end server-side RPC latency (decode, queue, inference, encode)")
                           .Register(*registry_)),
      queue_seconds_(prometheus::BuildHistogram()
                         .Name("scat_queue_duration_seconds")
                         .Help("Time a frame waited in the batcher before its batch started")
                         .Register(*registry_)
                         .Add({}, LatencyBuckets())),
      inference_seconds_(prometheus::BuildHistogram()
                             .Name("scat_inference_duration_seconds")
                             .Help("Forward-pass time of one batch")
                             .Register(*registry_)
                             .Add({}, LatencyBuckets())),
      batch_size_(prometheus::BuildHistogram()
                      .Name("scat_batch_size")
                      .Help("Frames per forward pass")
                      .Register(*registry_)
                      .Add({}, prometheus::Histogram::BucketBoundaries{1, 2, 4, 8, 16, 32, 64})),
      queue_depth_(prometheus::BuildGauge()
                       .Name("scat_queue_depth")
                       .Help("Frames waiting in the batcher, by priority")
                       .Register(*registry_)),
      inflight_(prometheus::BuildGauge()
                    .Name("scat_inflight_requests")
                    .Help("RPCs being handled now")
                    .Register(*registry_)
                    .Add({})),
      model_info_(prometheus::BuildGauge()
                      .Name("scat_model_info")
                      .Help("The model serving now (value 1), with its identity as labels")
                      .Register(*registry_)),
      model_load_seconds_(prometheus::BuildGauge()
                              .Name("scat_model_load_seconds")
                              .Help("Read, validation and warm-up time of the model serving now")
                              .Register(*registry_)
                              .Add({})),
      reloads_(prometheus::BuildCounter()
                   .Name("scat_model_reloads_total")
                   .Help("ReloadModel attempts by result (ok, refused)")
                   .Register(*registry_)),
      stress_tests_(prometheus::BuildCounter()
                        .Name("scat_stress_tests_total")
                        .Help("Finished StressTest RPCs by gRPC status code")
                        .Register(*registry_)),
      ready_(prometheus::BuildGauge()
                 .Name("scat_server_ready")
                 .Help("1 when the server is ready to serve (model loaded and warmed up, not draining)")
                 .Register(*registry_)
                 .Add({})),
      probe_mrr_(prometheus::BuildGauge()
                     .Name("scat_probe_mrr_ratio")
                     .Help("Mean resilience rate of the last live probe run (fraction; mRR 84.46 = 0.8446)")
                     .Register(*registry_)
                     .Add({})),
      probe_mce_(prometheus::BuildGauge()
                     .Name("scat_probe_mce_ratio")
                     .Help("Mean corruption error of the last live probe run against RoboDepth's MonoDepth2 (fraction)")
                     .Register(*registry_)
                     .Add({})),
      probe_rr_(prometheus::BuildGauge()
                    .Name("scat_probe_rr_ratio")
                    .Help("Resilience rate per corruption of the last live probe run (fraction)")
                    .Register(*registry_)),
      probe_ce_(prometheus::BuildGauge()
                    .Name("scat_probe_ce_ratio")
                    .Help("Corruption error per corruption of the last live probe run (fraction)")
                    .Register(*registry_)),
      probe_seconds_(prometheus::BuildGauge()
                         .Name("scat_probe_duration_seconds")
                         .Help("Wall time of the last successful live probe run")
                         .Register(*registry_)
                         .Add({})),
      probe_frames_(prometheus::BuildGauge()
                        .Name("scat_probe_canary_frames")
                        .Help("Canary frames scored by the last successful live probe run")
                        .Register(*registry_)
                        .Add({})),
      probe_finished_(prometheus::BuildGauge()
                          .Name("scat_probe_last_success_timestamp_seconds")
                          .Help("Unix time the last successful live probe run finished (0 = none yet)")
                          .Register(*registry_)
                          .Add({})),
      probe_runs_(prometheus::BuildCounter()
                      .Name("scat_probe_runs_total")
                      .Help("Live probe runs by result (OK or the failure's status code)")
                      .Register(*registry_)) {
  queue_depth_.Add({{"priority", "live"}});
  queue_depth_.Add({{"priority", "background"}});
  queue_depth_.Add({{"priority", "probe"}});
  reloads_.Add({{"result", "ok"}});
  reloads_.Add({{"result", "refused"}});
}

void MetricsReporter::RequestDone(const std::string& method, const std::string& code, double seconds) {
  requests_.Add({{"method", method}, {"code", code}}).Increment();
  prometheus::Histogram* h;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = request_seconds_by_method_.find(method);
    if (it == request_seconds_by_method_.end())
      it = request_seconds_by_method_.emplace(method, &request_seconds_.Add({{"method", method}}, LatencyBuckets())).first;
    h = it->second;
  }
  h->Observe(seconds);
}

void MetricsReporter::QueueWait(double seconds) { queue_seconds_.Observe(seconds); }

void MetricsReporter::BatchRan(int batch_size, double seconds) {
  batch_size_.Observe(batch_size);
  inference_seconds_.Observe(seconds);
}

void MetricsReporter::SetQueueDepth(const std::string& priority, int depth) {
  queue_depth_.Add({{"priority", priority}}).Set(depth);
}

void MetricsReporter::InflightAdd(int delta) { inflight_.Increment(delta); }

void MetricsReporter::ModelServing(const ModelIdentity& id, double load_seconds) {
  std::lock_guard<std::mutex> lock(mu_);
  if (model_info_current_) model_info_.Remove(model_info_current_);
  model_info_current_ = &model_info_.Add(
      {{"model_id", id.model_id}, {"version", id.version}, {"training_mode", id.training_mode},
       {"precision", id.precision}});
  model_info_current_->Set(1);
  model_load_seconds_.Set(load_seconds);
}

void MetricsReporter::ReloadDone(bool ok) { reloads_.Add({{"result", ok ? "ok" : "refused"}}).Increment(); }

void MetricsReporter::StressTestDone(const std::string& code) {
  stress_tests_.Add({{"code", code}}).Increment();
}

void MetricsReporter::SetReady(bool ready) { ready_.Set(ready ? 1 : 0); }

void MetricsReporter::ProbeDone(const StressTestResult& result, double finished_unix_seconds, int canary_frames) {
  const auto& s = result.summary;
  probe_mrr_.Set(s.mrr / 100);
  probe_mce_.Set(s.mce / 100);
  for (const auto& c : s.corruptions) {
    probe_rr_.Add({{"corruption", c.corruption}}).Set(c.rr);
    probe_ce_.Add({{"corruption", c.corruption}}).Set(c.ce);
  }
  probe_seconds_.Set(result.seconds);
  probe_frames_.Set(canary_frames);
  probe_finished_.Set(finished_unix_seconds);
  probe_runs_.Add({{"result", "OK"}}).Increment();
}

void MetricsReporter::ProbeFailed(const std::string& code) { probe_runs_.Add({{"result", code}}).Increment(); }

std::string MetricsReporter::Text() const {
  prometheus::TextSerializer serializer;
  return serializer.Serialize(registry_->Collect());
}

}  // namespace scat::serve
