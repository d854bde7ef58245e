// The dynamic batcher: batching, admission, expiry at dequeue, cancellation, priorities, stop.
#include "server/engine/batcher.h"

#include <gtest/gtest.h>

#include "server/metrics/metrics_reporter.h"
#include "tests/core/io/manual_clock_env.h"
#include "tests/server/engine/recording_metrics.h"
#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {

using testing::FakeDepthModel;
using testing::FakeLoadedModel;

std::shared_ptr<BatchJob> Job(const std::shared_ptr<const LoadedModel>& m, Priority p = Priority::kLive) {
  auto j = std::make_shared<BatchJob>();
  j->model = m;
  j->input = torch::zeros({1, 3, 64, 128});
  j->priority = p;
  return j;
}

struct Fixture {
  explicit Fixture(BatcherOptions o = {}, Env* env = Env::Default()) {
    model->Hold();
    batcher = Batcher::Create(o, &metrics, env).value();
  }
  // Engine tests see what the batcher reports through the interface it owns (a recording fake).
  explicit Fixture(BatcherOptions o, EngineMetrics* reporter) {
    model->Hold();
    batcher = Batcher::Create(o, reporter).value();
  }
  ~Fixture() {
    model->Release();
    batcher->Stop();
  }
  std::shared_ptr<FakeDepthModel> model = std::make_shared<FakeDepthModel>(0.25f);
  std::shared_ptr<const LoadedModel> loaded = FakeLoadedModel(model);
  MetricsReporter metrics;
  std::unique_ptr<Batcher> batcher;
};

// Jobs a test has submitted, with the futures of their results, in submission order.
struct Submitted {
  void Add(Batcher& batcher, std::shared_ptr<BatchJob> job) {
    done.push_back(job->result.get_future());
    ASSERT_TRUE(batcher.Submit(job).ok());
    jobs.push_back(std::move(job));
  }
  std::vector<std::shared_ptr<BatchJob>> jobs;
  std::vector<std::future<StatusOr<BatchOutput>>> done;
};

// One frame keeps the single inference thread busy while six more queue; then all run: the
// first alone, the six in batches of at most max_batch_size (4). Every result checked.
void RunOneThenSixQueued(Fixture& f) {
  auto first = Job(f.loaded);
  auto first_done = first->result.get_future();
  ASSERT_TRUE(f.batcher->Submit(first).ok());
  f.model->WaitEntered(1);  // the single inference thread is busy with `first`
  Submitted queued;
  for (int i = 0; i < 6; ++i) queued.Add(*f.batcher, Job(f.loaded));
  EXPECT_EQ(f.batcher->queue_depth(Priority::kLive), 6);
  f.model->Release();
  ASSERT_TRUE(first_done.get().ok());
  for (auto& d : queued.done) {
    auto r = d.get();
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->disparity.sizes(), (std::vector<int64_t>{1, 64, 128}));
    EXPECT_FLOAT_EQ(r->disparity[0][10][10].item<float>(), 0.25f);
  }
}

TEST(Batcher, QueuedFramesRunAsOneBatch) {
  BatcherOptions o;
  o.max_batch_size = 4;
  Fixture f(o);
  RunOneThenSixQueued(f);
  EXPECT_EQ(f.model->batch_sizes(), (std::vector<int64_t>{1, 4, 2}));
}

// What the batcher reports through EngineMetrics: one BatchRan per forward pass with its
// size, one QueueWait per frame, and the live queue depth rising to what was queued and back
// to zero.
TEST(Batcher, ReportsBatchesWaitsAndDepthsThroughTheEngineInterface) {
  BatcherOptions o;
  o.max_batch_size = 4;
  testing::RecordingMetrics recorded;
  Fixture f(o, &recorded);
  RunOneThenSixQueued(f);
  f.batcher->Stop();
  const auto r = recorded.Get();
  EXPECT_EQ(r.batch_sizes, (std::vector<int>{1, 4, 2}));
  ASSERT_EQ(r.queue_waits.size(), 7u);
  for (double w : r.queue_waits) EXPECT_GE(w, 0.0);
  EXPECT_EQ(r.max_queue_depth.at("live"), 6);
  EXPECT_EQ(r.queue_depth.at("live"), 0);
  EXPECT_EQ(r.queue_depth.at("background"), 0);
}


TEST(Batcher, FullQueueIsRefusedAtOnceWithResourceExhausted) {
  BatcherOptions o;
  o.max_batch_size = 1;
  o.max_queue_size = 2;
  Fixture f(o);
  auto running = Job(f.loaded);
  ASSERT_TRUE(f.batcher->Submit(running).ok());
  f.model->WaitEntered(1);
  ASSERT_TRUE(f.batcher->Submit(Job(f.loaded)).ok());
  ASSERT_TRUE(f.batcher->Submit(Job(f.loaded)).ok());
  Status s = f.batcher->Submit(Job(f.loaded));
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(s.message(), "request queue is full (2 live frames waiting); retry with backoff or add capacity");
  // Background frames have their own bound.
  EXPECT_TRUE(f.batcher->Submit(Job(f.loaded, Priority::kBackground)).ok());
}

TEST(Batcher, ExpiredDeadlineIsAnsweredAtDequeueWithoutRunning) {
  Fixture f;
  auto running = Job(f.loaded);
  ASSERT_TRUE(f.batcher->Submit(running).ok());
  f.model->WaitEntered(1);
  auto late = Job(f.loaded);
  late->deadline = BatchJob::Clock::now();  // expired by the time it is dequeued
  auto late_done = late->result.get_future();
  ASSERT_TRUE(f.batcher->Submit(late).ok());
  f.model->Release();
  auto r = late_done.get();
  EXPECT_EQ(r.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_NE(r.status().message().find("ms in the queue, before inference"), std::string::npos) << r.status();
  EXPECT_EQ(f.model->batch_sizes(), (std::vector<int64_t>{1}));  // the late frame never ran
}

TEST(Batcher, CancelledCallIsDropped) {
  Fixture f;
  auto running = Job(f.loaded);
  ASSERT_TRUE(f.batcher->Submit(running).ok());
  f.model->WaitEntered(1);
  auto gone = Job(f.loaded);
  gone->is_cancelled = [] { return true; };
  auto gone_done = gone->result.get_future();
  ASSERT_TRUE(f.batcher->Submit(gone).ok());
  f.model->Release();
  auto r = gone_done.get();
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(r.status().message(), "call cancelled by the client while queued");
  EXPECT_EQ(f.model->batch_sizes(), (std::vector<int64_t>{1}));
}

TEST(Batcher, LiveFramesGoBeforeBackgroundFrames) {
  BatcherOptions o;
  o.max_batch_size = 1;
  Fixture f(o);
  auto running = Job(f.loaded);
  ASSERT_TRUE(f.batcher->Submit(running).ok());
  f.model->WaitEntered(1);
  auto bg = Job(f.loaded, Priority::kBackground);
  bg->input.fill_(2);
  auto live = Job(f.loaded, Priority::kLive);
  live->input.fill_(1);
  auto bg_done = bg->result.get_future();
  auto live_done = live->result.get_future();
  ASSERT_TRUE(f.batcher->Submit(bg).ok());  // queued first ...
  ASSERT_TRUE(f.batcher->Submit(live).ok());
  f.model->Release();
  EXPECT_TRUE(live_done.get().ok());
  EXPECT_TRUE(bg_done.get().ok());
  EXPECT_EQ(f.model->first_values(), (std::vector<float>{0, 1, 2}));  // ... but live ran first
}

TEST(Batcher, ProbeFramesRunLastAndAloneOnePerPass) {
  BatcherOptions o;
  o.max_batch_size = 4;
  o.probe_idle_us = 0;
  Fixture f(o);
  auto running = Job(f.loaded);
  ASSERT_TRUE(f.batcher->Submit(running).ok());
  f.model->WaitEntered(1);
  Submitted queued;
  auto add = [&](Priority p, float value) {
    auto job = Job(f.loaded, p);
    job->input.fill_(value);
    queued.Add(*f.batcher, std::move(job));
  };
  add(Priority::kProbe, 3);  // queued first ...
  add(Priority::kProbe, 3);
  add(Priority::kBackground, 2);
  add(Priority::kLive, 1);
  add(Priority::kLive, 1);
  EXPECT_EQ(f.batcher->queue_depth(Priority::kProbe), 2);
  EXPECT_EQ(testing::MetricValue(f.metrics.Text(), "scat_queue_depth{priority=\"probe\"}"), 2);
  f.model->Release();
  for (auto& d : queued.done) EXPECT_TRUE(d.get().ok());
  // ... but ran last, never batched with other frames, one per forward pass.
  EXPECT_EQ(f.model->batch_sizes(), (std::vector<int64_t>{1, 3, 1, 1}));
  EXPECT_EQ(f.model->first_values(), (std::vector<float>{0, 1, 3, 3}));
}

TEST(Batcher, ProbeFramesWaitUntilLiveTrafficIsQuiet) {
  BatcherOptions o;
  o.probe_idle_us = 3600LL * 1000 * 1000;  // live traffic is never quiet for an hour here
  Fixture f(o);
  auto live = Job(f.loaded);
  auto live_done = live->result.get_future();
  ASSERT_TRUE(f.batcher->Submit(live).ok());
  f.model->WaitEntered(1);
  auto probe = Job(f.loaded, Priority::kProbe);
  auto probe_done = probe->result.get_future();
  ASSERT_TRUE(f.batcher->Submit(probe).ok());
  f.model->Release();
  ASSERT_TRUE(live_done.get().ok());
  // One live arrival gives no rhythm to fit a probe pass into, and the quiet time is an hour.
  EXPECT_EQ(f.batcher->queue_depth(Priority::kProbe), 1);
  EXPECT_EQ(f.model->batch_sizes(), (std::vector<int64_t>{1}));
  f.batcher->Stop();
  EXPECT_EQ(probe_done.get().status().code(), StatusCode::kUnavailable);
}

// The tests below run the batcher on a clock that moves only when the test says so: each
// outcome is decided by clock time, never by how long the machine took.

TEST(Batcher, DeadlinesAreReadOnTheEnvClock) {
  scat::testing::ManualClockEnv clock;
  Fixture f({}, &clock);
  auto running = Job(f.loaded);
  ASSERT_TRUE(f.batcher->Submit(running).ok());
  f.model->WaitEntered(1);
  auto soon = Job(f.loaded);
  soon->deadline = clock.Now() + std::chrono::milliseconds(100);
  soon->input.fill_(1);
  auto later = Job(f.loaded);
  later->deadline = clock.Now() + std::chrono::seconds(10);
  later->input.fill_(2);
  auto soon_done = soon->result.get_future();
  auto later_done = later->result.get_future();
  ASSERT_TRUE(f.batcher->Submit(soon).ok());
  ASSERT_TRUE(f.batcher->Submit(later).ok());
  clock.Advance(std::chrono::milliseconds(200));  // past the first deadline only
  f.model->Release();
  auto r = soon_done.get();
  EXPECT_EQ(r.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(r.status().message(), "deadline expired after 200.000000 ms in the queue, before inference");
  ASSERT_TRUE(later_done.get().ok());
  EXPECT_EQ(f.model->first_values(), (std::vector<float>{0, 2}));  // the expired frame never ran
}

TEST(Batcher, ACancellationCloseToTheDeadlineIsReportedAsTheDeadline) {
  scat::testing::ManualClockEnv clock;
  Fixture f({}, &clock);
  auto running = Job(f.loaded);
  ASSERT_TRUE(f.batcher->Submit(running).ok());
  f.model->WaitEntered(1);
  auto near = Job(f.loaded);  // the client's deadline passed first; its cancel arrived before ours
  near->deadline = clock.Now() + std::chrono::milliseconds(200);
  near->is_cancelled = [] { return true; };
  auto far = Job(f.loaded);
  far->deadline = clock.Now() + std::chrono::seconds(5);
  far->is_cancelled = [] { return true; };
  auto near_done = near->result.get_future();
  auto far_done = far->result.get_future();
  ASSERT_TRUE(f.batcher->Submit(near).ok());
  ASSERT_TRUE(f.batcher->Submit(far).ok());
  f.model->Release();
  EXPECT_EQ(near_done.get().status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(far_done.get().status().code(), StatusCode::kCancelled);
  EXPECT_EQ(f.model->batch_sizes(), (std::vector<int64_t>{1}));
}

TEST(Batcher, TheBatchingDelayRunsOnTheClock) {
  scat::testing::ManualClockEnv clock;
  BatcherOptions o;
  o.max_batch_size = 4;
  o.max_queue_delay_us = 1000 * 1000;
  Fixture f(o, &clock);
  f.model->Release();
  Submitted queued;
  for (int i = 0; i < 3; ++i) queued.Add(*f.batcher, Job(f.loaded));
  // Three of four frames and no clock time passed: the batch waits to fill.
  EXPECT_EQ(f.batcher->queue_depth(Priority::kLive), 3);
  EXPECT_TRUE(f.model->batch_sizes().empty());
  clock.Advance(std::chrono::seconds(1));  // the oldest frame has waited the delay
  for (auto& d : queued.done) {
    auto r = d.get();
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->batch_size, 3);
    EXPECT_DOUBLE_EQ(r->queue_seconds, 1.0);
  }
  EXPECT_EQ(f.model->batch_sizes(), (std::vector<int64_t>{3}));
}

TEST(Batcher, AProbeFrameRunsOnceLiveTrafficHasBeenQuietForTheIdleTime) {
  scat::testing::ManualClockEnv clock;
  BatcherOptions o;
  o.probe_idle_us = 1000 * 1000;
  Fixture f(o, &clock);
  auto live = Job(f.loaded);
  auto live_done = live->result.get_future();
  ASSERT_TRUE(f.batcher->Submit(live).ok());
  f.model->WaitEntered(1);
  auto probe = Job(f.loaded, Priority::kProbe);
  probe->input.fill_(3);
  auto probe_done = probe->result.get_future();
  ASSERT_TRUE(f.batcher->Submit(probe).ok());
  f.model->Release();
  ASSERT_TRUE(live_done.get().ok());
  EXPECT_EQ(f.batcher->queue_depth(Priority::kProbe), 1);  // no clock time since the live frame
  clock.Advance(std::chrono::seconds(1));
  auto r = probe_done.get();
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(f.model->first_values(), (std::vector<float>{0, 3}));
}

TEST(Batcher, StopAnswersQueuedFramesWithUnavailable) {
  auto model = std::make_shared<FakeDepthModel>();
  auto loaded = FakeLoadedModel(model);
  model->Hold();
  auto batcher = Batcher::Create({}, nullptr).value();
  auto running = Job(loaded);
  auto running_done = running->result.get_future();
  ASSERT_TRUE(batcher->Submit(running).ok());
  model->WaitEntered(1);
  auto queued = Job(loaded);
  auto queued_done = queued->result.get_future();
  ASSERT_TRUE(batcher->Submit(queued).ok());
  std::thread stopper([&] { batcher->Stop(); });
  auto r = queued_done.get();
  EXPECT_EQ(r.status().code(), StatusCode::kUnavailable);
  model->Release();
  stopper.join();
  EXPECT_TRUE(running_done.get().ok());  // the running batch finished
  EXPECT_EQ(batcher->Submit(Job(loaded)).code(), StatusCode::kUnavailable);
}

TEST(Batcher, BadOptionsAreRefused) {
  BatcherOptions o;
  o.max_batch_size = 0;
  EXPECT_EQ(Batcher::Create(o, nullptr).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace scat::serve
