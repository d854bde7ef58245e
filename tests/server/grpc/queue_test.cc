// Overload and expiry over gRPC: a full queue answers RESOURCE_EXHAUSTED at once, a frame
// that waited past its deadline is not run, and the metrics count both.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include <future>

#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {

using namespace testing;

class QueueTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerOptions o = TestOptions();
    o.batching.max_batch_size = 1;
    o.batching.max_queue_size = 1;
    server_ = DepthServer::Create(o, FakeLoader(model_)).value();
    ASSERT_TRUE(server_->LoadInitialModel().ok());  // warm-up ran one forward pass
    stub_ = pb::DepthService::NewStub(Connect(*server_));
  }
  void TearDown() override { model_->Release(); }
  std::future<grpc::Status> Async(double deadline_seconds = 30) {
    return std::async(std::launch::async, [this, deadline_seconds] {
      pb::EstimateResponse resp;
      auto ctx = Ctx(deadline_seconds);
      return stub_->Estimate(ctx.get(), RawRequest(64, 64), &resp);
    });
  }
  std::shared_ptr<FakeDepthModel> model_ = std::make_shared<FakeDepthModel>();
  std::unique_ptr<DepthServer> server_;
  std::unique_ptr<pb::DepthService::Stub> stub_;
};

TEST_F(QueueTest, FullQueueIsRefusedWithResourceExhausted) {
  model_->Hold();
  auto running = Async();
  model_->WaitEntered(2);  // warm-up + this one
  auto queued = Async();
  ASSERT_TRUE(Eventually([&] { return server_->batcher().queue_depth(Priority::kLive) == 1; }));
  pb::EstimateResponse resp;
  auto ctx = Ctx();
  grpc::Status s = stub_->Estimate(ctx.get(), RawRequest(64, 64), &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(s.error_message(), "request queue is full (1 live frames waiting); retry with backoff or add capacity");
  model_->Release();
  EXPECT_TRUE(running.get().ok());
  EXPECT_TRUE(queued.get().ok());
  const std::string text = server_->metrics().Text();
  EXPECT_EQ(MetricValue(text, "scat_requests_total{code=\"RESOURCE_EXHAUSTED\",method=\"Estimate\"}"), 1);
  EXPECT_EQ(MetricValue(text, "scat_requests_total{code=\"OK\",method=\"Estimate\"}"), 2);
}

TEST_F(QueueTest, FrameThatWaitedPastItsDeadlineIsNotRun) {
  model_->Hold();
  auto running = Async();
  model_->WaitEntered(2);
  // A deadline long enough for the frame to reach the queue even on a loaded machine (a frame
  // that expires in transit never reaches the handler), short enough to expire while held.
  auto late = Async(1.0);
  ASSERT_TRUE(Eventually([&] { return server_->batcher().queue_depth(Priority::kLive) == 1; }));
  EXPECT_EQ(late.get().error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  // The server's copy of the deadline is later than the client's by the transit time, and the
  // client's cancellation may still be on its way: let both pass before the queue moves.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  model_->Release();
  EXPECT_TRUE(running.get().ok());
  // Server side the handler ends when its frame is dequeued, expired, without a forward pass.
  EXPECT_TRUE(Eventually([&] {
    return MetricValue(server_->metrics().Text(),
                       "scat_requests_total{code=\"DEADLINE_EXCEEDED\",method=\"Estimate\"}") == 1;
  })) << server_->metrics().Text().substr(0, 1500);
  EXPECT_EQ(model_->batch_sizes().size(), 2u);  // warm-up and `running` only
}

}  // namespace
}  // namespace scat::serve
