#include "server/rpc/depth_service.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "server/rpc/grpc_status.h"
#include "server/rpc/proto_convert.h"
#include "server/stress/stress_test.h"

namespace scat::serve {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The call's deadline on the steady clock (max when the client set none).
Clock::time_point SteadyDeadline(const grpc::ServerContext* ctx) {
  const auto d = ctx->deadline();
  if (d == std::chrono::system_clock::time_point::max()) return Clock::time_point::max();
  const auto left = d - std::chrono::system_clock::now();
  if (left > std::chrono::hours(24 * 365)) return Clock::time_point::max();
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(left);
}

}  // namespace

grpc::Status DepthServiceImpl::Authenticate(const grpc::ServerContext* ctx, Access access) const {
  if (auth_token_.empty()) return grpc::Status::OK;
  if (access == Access::kUser && options_.auth_scope == "admin") return grpc::Status::OK;
  const std::string expected = "Bearer " + auth_token_;
  const auto& md = ctx->client_metadata();
  auto it = md.find("authorization");
  bool match = false;
  if (it != md.end() && it->second.size() == expected.size()) {
    unsigned char diff = 0;  // constant time in the token's length
    const char* got = it->second.data();
    for (size_t i = 0; i < expected.size(); ++i) diff |= static_cast<unsigned char>(got[i] ^ expected[i]);
    match = diff == 0;
  }
  if (match) return grpc::Status::OK;
  return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                      it == md.end() ? "missing bearer token (metadata 'authorization: Bearer <token>')"
                                     : "wrong bearer token");
}

grpc::Status DepthServiceImpl::Handle(grpc::ServerContext* ctx, const char* method, Access access,
                                      const std::function<Status()>& body) {
  const auto t0 = Clock::now();
  metrics_->InflightAdd(1);
  grpc::Status gs = Authenticate(ctx, access);
  if (gs.ok()) {
    Status s;
    try {
      s = body();
    } catch (const std::exception& e) {  // a bug, not an expected failure: keep serving
      s = InternalError(std::string("unexpected exception: ") + e.what());
    }
    gs = ToGrpcStatus(s);
  }
  metrics_->InflightAdd(-1);
  const double seconds = Since(t0);
  const char* code = GrpcCodeName(gs.error_code());
  metrics_->RequestDone(method, code, seconds);
  // One line per request (debug level), key=value.
  if (gs.ok()) spdlog::debug("event=rpc method={} code=OK ms={:.2f} peer={}", method, 1000 * seconds, ctx->peer());
  else
    spdlog::debug("event=rpc method={} code={} ms={:.2f} peer={} message=\"{}\"", method, code, 1000 * seconds,
                  ctx->peer(), gs.error_message());
  return gs;
}

Status DepthServiceImpl::CheckServing() const {
  if (draining_) return UnavailableError("server is draining (shutting down); send frames elsewhere");
  if (!ready_) return UnavailableError("server is not ready (model loading or warming up)");
  return Status::Ok();
}

StatusOr<FrameRequest> DepthServiceImpl::ToFrameRequest(grpc::ServerContext* ctx,
                                                        const pb::EstimateRequest& req) const {
  ASSIGN_OR_RETURN(DecodedFrame f, DecodeFrame(req.image(), options_.max_pixels));
  FrameRequest fr;
  fr.image = f.image;
  fr.order = f.order;
  fr.scale = req.options().scale() == 0 ? 1.0 : req.options().scale();
  fr.priority = Priority::kLive;
  fr.deadline = SteadyDeadline(ctx);
  fr.is_cancelled = [ctx] { return ctx->IsCancelled(); };
  return fr;
}

grpc::Status DepthServiceImpl::Estimate(grpc::ServerContext* ctx, const pb::EstimateRequest* req,
                                        pb::EstimateResponse* resp) {
  return Handle(ctx, "Estimate", Access::kUser, [&]() -> Status {
    const auto t0 = Clock::now();
    RETURN_IF_ERROR(CheckServing());
    ASSIGN_OR_RETURN(FrameRequest fr, ToFrameRequest(ctx, *req));
    ASSIGN_OR_RETURN(FrameResult r, engine_->Run(fr));
    RETURN_IF_ERROR(FillEstimateResponse(r, req->options().output_format(), resp));
    resp->set_request_id(req->options().request_id());
    resp->mutable_timings()->set_total_seconds(Since(t0));
    return Status::Ok();
  });
}

grpc::Status DepthServiceImpl::EstimateStream(
    grpc::ServerContext* ctx, grpc::ServerReaderWriter<pb::StreamResponse, pb::EstimateRequest>* stream) {
  return Handle(ctx, "EstimateStream", Access::kUser, [&]() -> Status {
    RETURN_IF_ERROR(CheckServing());
    // The reader (this thread) decodes and submits; the writer answers in request order.
    // At most stream_window frames are in flight: past that the reader stops reading, and
    // HTTP/2 flow control holds the client back.
    struct Item {
      uint64_t sequence;
      Clock::time_point start;
      pb::EstimateRequest request;  // raw frames point into it until submitted
      StatusOr<PendingFrame> pending = InternalError("not submitted");
    };
    std::mutex mu;
    std::condition_variable cv;
    std::deque<std::unique_ptr<Item>> items;
    bool reading_done = false, write_failed = false;
    std::thread writer([&] {
      while (true) {
        std::unique_ptr<Item> item;
        {
          std::unique_lock<std::mutex> lock(mu);
          cv.wait(lock, [&] { return !items.empty() || reading_done; });
          if (items.empty()) return;
          item = std::move(items.front());
          items.pop_front();
        }
        cv.notify_all();
        pb::StreamResponse out;
        out.set_sequence(item->sequence);
        Status s = item->pending.status();
        if (s.ok()) {
          auto r = engine_->Finish(std::move(item->pending).value());
          s = r.status();
          if (r.ok()) s = FillEstimateResponse(*r, item->request.options().output_format(), out.mutable_response());
        }
        if (s.ok()) {
          out.mutable_response()->set_request_id(item->request.options().request_id());
          out.mutable_response()->mutable_timings()->set_total_seconds(Since(item->start));
        } else {
          out.clear_response();
          out.set_error_code(static_cast<int>(s.code()));
          out.set_error_message(s.message());
        }
        if (!stream->Write(out)) {
          std::lock_guard<std::mutex> lock(mu);
          write_failed = true;
        }
      }
    });
    uint64_t sequence = 0;
    while (true) {
      auto item = std::make_unique<Item>();
      if (!stream->Read(&item->request)) break;
      item->start = Clock::now();
      item->sequence = sequence++;
      {
        std::unique_lock<std::mutex> lock(mu);
        cv.wait(lock, [&] { return static_cast<int>(items.size()) < options_.stream_window || write_failed; });
        if (write_failed) break;
      }
      Status serving = CheckServing();
      if (!serving.ok()) {
        item->pending = serving;
      } else {
        auto fr = ToFrameRequest(ctx, item->request);
        item->pending = fr.ok() ? engine_->Submit(*fr) : StatusOr<PendingFrame>(fr.status());
      }
      {
        std::lock_guard<std::mutex> lock(mu);
        items.push_back(std::move(item));
      }
      cv.notify_all();
    }
    {
      std::lock_guard<std::mutex> lock(mu);
      reading_done = true;
    }
    cv.notify_all();
    writer.join();
    if (write_failed) return CancelledError("client went away while the stream was being answered");
    return Status::Ok();
  });
}

grpc::Status DepthServiceImpl::StressTest(grpc::ServerContext* ctx, const pb::StressTestRequest* req,
                                          grpc::ServerWriter<pb::StressTestResponse>* writer) {
  grpc::Status gs = Handle(ctx, "StressTest", Access::kUser, [&]() -> Status {
    RETURN_IF_ERROR(CheckServing());
    ASSIGN_OR_RETURN(DecodedFrame f, DecodeFrame(req->image(), options_.max_pixels));
    StressTestSpec spec;
    spec.rgb = ToRgb(f);
    if (!req->ground_truth_png16().empty()) {
      ASSIGN_OR_RETURN(spec.ground_truth, DecodeDepthPng16(req->ground_truth_png16()));
    }
    spec.corruptions.assign(req->corruptions().begin(), req->corruptions().end());
    spec.severities.assign(req->severities().begin(), req->severities().end());
    if (req->seed() != 0) spec.seed = req->seed();
    spec.deadline = SteadyDeadline(ctx);
    spec.is_cancelled = [ctx] { return ctx->IsCancelled(); };
    RETURN_IF_ERROR(ResolveStressSpec(&spec));
    auto progress = [&](int done, int total, const StressCaseResult& last) {
      pb::StressTestResponse msg;
      msg.mutable_progress()->set_done(done);
      msg.mutable_progress()->set_total(total);
      ToProto(last, msg.mutable_progress()->mutable_last_case());
      writer->Write(msg);
    };
    ASSIGN_OR_RETURN(StressTestResult r, RunStressTest(*engine_, spec, progress));
    pb::StressTestResponse final_msg;
    ToProto(r, final_msg.mutable_report());
    writer->Write(final_msg);
    spdlog::info("event=stress_test cases={} seconds={:.2f} mrr={:.2f} mce={:.2f} reference={}", r.cases.size(),
                 r.seconds, r.summary.mrr, r.summary.mce, r.against_ground_truth ? "ground_truth" : "clean_prediction");
    return Status::Ok();
  });
  metrics_->StressTestDone(GrpcCodeName(gs.error_code()));
  return gs;
}

grpc::Status DepthServiceImpl::GetModelMetadata(grpc::ServerContext* ctx, const pb::GetModelMetadataRequest*,
                                                pb::GetModelMetadataResponse* resp) {
  return Handle(ctx, "GetModelMetadata", Access::kUser, [&]() -> Status {
    auto m = models_->Current();
    if (!m) return UnavailableError("no model is loaded yet");
    const CheckpointMetadata& md = m->estimator->metadata();
    ToProto(m->identity, resp->mutable_model());
    resp->set_checkpoint_path(m->path);
    resp->set_num_layers(md.architecture.num_layers);
    resp->set_kappa(md.architecture.kappa);
    resp->set_kappa_form(md.ToJson()["architecture"].value("kappa_form", ""));
    resp->set_input_width(m->estimator->input_width());
    resp->set_input_height(m->estimator->input_height());
    resp->set_min_depth(md.architecture.min_depth);
    resp->set_max_depth(md.architecture.max_depth);
    resp->set_depth_scale(md.depth_scale);
    resp->set_created_at(md.created_at);
    resp->set_project_version(md.project_version);
    resp->set_metadata_json(md.ToJson().dump());
    resp->set_load_seconds(m->load_seconds);
    resp->set_precision(m->identity.precision);
    return Status::Ok();
  });
}

grpc::Status DepthServiceImpl::ServerLive(grpc::ServerContext* ctx, const pb::ServerLiveRequest*,
                                          pb::ServerLiveResponse* resp) {
  return Handle(ctx, "ServerLive", Access::kUser, [&] {
    resp->set_live(true);
    return Status::Ok();
  });
}

grpc::Status DepthServiceImpl::ServerReady(grpc::ServerContext* ctx, const pb::ServerReadyRequest*,
                                           pb::ServerReadyResponse* resp) {
  return Handle(ctx, "ServerReady", Access::kUser, [&] {
    resp->set_ready(ready());
    return Status::Ok();
  });
}

grpc::Status DepthServiceImpl::ModelReady(grpc::ServerContext* ctx, const pb::ModelReadyRequest*,
                                          pb::ModelReadyResponse* resp) {
  return Handle(ctx, "ModelReady", Access::kUser, [&] {
    auto m = models_->Current();
    resp->set_ready(m != nullptr && ready_);
    if (m) ToProto(m->identity, resp->mutable_model());
    return Status::Ok();
  });
}

grpc::Status DepthServiceImpl::ReloadModel(grpc::ServerContext* ctx, const pb::ReloadModelRequest* req,
                                           pb::ReloadModelResponse* resp) {
  return Handle(ctx, "ReloadModel", Access::kAdmin, [&]() -> Status {
    if (draining_) return UnavailableError("server is draining; not reloading");
    ASSIGN_OR_RETURN(ReloadResult r, models_->Reload(req->checkpoint()));
    ToProto(r.previous, resp->mutable_previous());
    ToProto(r.current, resp->mutable_current());
    resp->set_load_seconds(r.load_seconds);
    return Status::Ok();
  });
}

grpc::Status DepthServiceImpl::GetProbeResults(grpc::ServerContext* ctx, const pb::GetProbeResultsRequest*,
                                               pb::GetProbeResultsResponse* resp) {
  return Handle(ctx, "GetProbeResults", Access::kUser, [&]() -> Status {
    if (!probe_) return UnavailableError("the live robustness probe is off (probe.interval_seconds = 0)");
    ASSIGN_OR_RETURN(ProbeResult r, probe_->Latest());
    resp->set_available(true);
    ToProto(r.result, resp->mutable_report());
    resp->set_finished_at(r.finished_at);
    resp->set_canary_frames(r.canary_frames);
    resp->set_run(r.run);
    return Status::Ok();
  });
}

}  // namespace scat::serve
