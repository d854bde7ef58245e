// Streams that clients abandon: 1,000 EstimateStream calls opened and dropped mid-flight, and
// a client that keeps writing but stops reading. The server frees every one (no request left
// in flight, no frame left queued), is held back by flow control instead of buffering without
// bound, and serves other clients throughout.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <unistd.h>

#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {

using namespace testing;

double RssMiB() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1 << 20);
}

bool EstimateOk(pb::DepthService::Stub& stub) {
  pb::EstimateResponse resp;
  auto ctx = Ctx(10);
  return stub.Estimate(ctx.get(), RawRequest(64, 32), &resp).ok() && resp.width() == 64;
}

std::string Metrics(DepthServer& s) { return s.metrics().Text(); }

// A server over a fake model with a stream window of 2 frames, serving.
std::unique_ptr<DepthServer> StartServer() {
  ServerOptions o = TestOptions();
  o.stream_window = 2;
  auto server = DepthServer::Create(o, FakeLoader(std::make_shared<FakeDepthModel>())).value();
  EXPECT_TRUE(server->LoadInitialModel().ok());
  return server;
}

TEST(StreamChurn, AThousandStreamsDroppedMidFlightLeaveNothingBehind) {
  auto server = StartServer();
  auto stub = pb::DepthService::NewStub(Connect(*server));
  const int waves = 10, per_wave = 100;  // 100: the connection's max_concurrent_streams
  int cancelled = 0, answered = 0, refused = 0, other_errors = 0;
  double rss_after_first = 0;
  for (int wave = 0; wave < waves; ++wave) {
    std::vector<std::unique_ptr<grpc::ClientContext>> ctxs;
    std::vector<std::unique_ptr<grpc::ClientReaderWriter<pb::EstimateRequest, pb::StreamResponse>>> streams;
    for (int i = 0; i < per_wave; ++i) {
      ctxs.push_back(Ctx(60));
      streams.push_back(stub->EstimateStream(ctxs.back().get()));
      for (int f = 0; f < 3; ++f) ASSERT_TRUE(streams.back()->Write(RawRequest(48, 32)));
    }
    // Every other stream reads one answer; then all of them are dropped with frames in flight.
    for (int i = 0; i < per_wave; i += 2) {
      pb::StreamResponse r;
      if (!streams[i]->Read(&r)) continue;
      // 300 frames at once overflow the live queue (64): those are refused inline, at once.
      if (r.error_code() == 0) ++answered;
      else if (r.error_code() == static_cast<int>(grpc::StatusCode::RESOURCE_EXHAUSTED)) ++refused;
      else ++other_errors;
    }
    for (auto& c : ctxs) c->TryCancel();
    for (auto& s : streams) cancelled += s->Finish().error_code() == grpc::StatusCode::CANCELLED;
    if (wave == 0) rss_after_first = RssMiB();
    EXPECT_TRUE(EstimateOk(*stub)) << "wave " << wave;  // served between the waves
  }
  EXPECT_EQ(cancelled, waves * per_wave);
  EXPECT_EQ(answered + refused, waves * per_wave / 2);
  EXPECT_GT(answered, 0);
  EXPECT_EQ(other_errors, 0);
  // Every handler and writer thread finished: nothing in flight, nothing queued.
  EXPECT_TRUE(Eventually([&] { return MetricValue(Metrics(*server), "scat_inflight_requests") == 0; }))
      << Metrics(*server);
  EXPECT_EQ(MetricValue(Metrics(*server), "scat_queue_depth{priority=\"live\"}"), 0);
  EXPECT_TRUE(EstimateOk(*stub));
  const double growth = RssMiB() - rss_after_first;
  std::printf("1,000 dropped streams: RSS after the first wave %.0f MiB, growth since %.1f MiB\n", rss_after_first,
              growth);
  EXPECT_LT(growth, 64.0);  // 900 more dropped streams keep nothing (a leak of one frame each would be ~4 MiB)
}

TEST(StreamChurn, AClientThatStopsReadingIsHeldBackAndOthersAreServed) {
  auto server = StartServer();
  auto stub = pb::DepthService::NewStub(Connect(*server));
  auto ctx = Ctx(120);
  auto stream = stub->EstimateStream(ctx.get());
  const int offered = 2000;  // 2000 x 96 KiB frames: far more than any flow-control window
  std::atomic<int> written{0};
  std::thread writer([&] {
    for (int i = 0; i < offered; ++i) {
      if (!stream->Write(RawRequest(128, 256))) return;
      ++written;
    }
  });
  // The writes stop: the server stopped reading and HTTP/2 flow control holds the client.
  int last = -1;
  ASSERT_TRUE(Eventually([&] {
    const int now = written.load();
    const bool still = now == last && now > 0;
    last = now;
    return still;
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const int held_at = written.load();
  EXPECT_LT(held_at, offered);
  // Others are served while it hangs.
  auto other = pb::DepthService::NewStub(Connect(*server));
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(EstimateOk(*other));
  EXPECT_EQ(MetricValue(Metrics(*server), "scat_inflight_requests"), 1);  // the stuck stream alone
  ctx->TryCancel();
  writer.join();
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_TRUE(Eventually([&] { return MetricValue(Metrics(*server), "scat_inflight_requests") == 0; }));
  EXPECT_EQ(MetricValue(Metrics(*server), "scat_queue_depth{priority=\"live\"}"), 0);
  std::printf("a client that stops reading was held back after %d of %d frames\n", held_at, offered);
}

}  // namespace
}  // namespace scat::serve
