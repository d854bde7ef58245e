// EstimateStream: responses in request order, per-frame errors without ending the stream.
#include <gtest/gtest.h>

#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {

using namespace testing;

TEST(EstimateStream, AnswersInRequestOrderAndReportsBadFramesInline) {
  auto model = std::make_shared<FakeDepthModel>();
  ServerOptions o = TestOptions();
  o.stream_window = 3;
  o.batching.max_batch_size = 4;
  auto server = DepthServer::Create(o, FakeLoader(model)).value();
  ASSERT_TRUE(server->LoadInitialModel().ok());
  auto stub = pb::DepthService::NewStub(Connect(*server));
  auto ctx = Ctx();
  auto stream = stub->EstimateStream(ctx.get());
  const int n = 12;
  std::thread writer([&] {
    for (int i = 0; i < n; ++i) {
      pb::EstimateRequest req = RawRequest(32 + 8 * i, 40);
      if (i == 5) req.mutable_image()->set_encoded("garbage");
      req.mutable_options()->set_request_id("f" + std::to_string(i));
      ASSERT_TRUE(stream->Write(req));
    }
    stream->WritesDone();
  });
  std::vector<pb::StreamResponse> got;
  pb::StreamResponse r;
  while (stream->Read(&r)) got.push_back(r);
  writer.join();
  ASSERT_TRUE(stream->Finish().ok());
  ASSERT_EQ(got.size(), static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(got[i].sequence(), static_cast<uint64_t>(i));
    if (i == 5) {
      EXPECT_EQ(got[i].error_code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
      EXPECT_EQ(got[i].error_message(), "cannot decode image: unknown or malformed format");
      EXPECT_FALSE(got[i].has_response());
    } else {
      EXPECT_EQ(got[i].error_code(), 0);
      EXPECT_EQ(got[i].response().request_id(), "f" + std::to_string(i));
      EXPECT_EQ(got[i].response().width(), static_cast<uint32_t>(32 + 8 * i));
    }
  }
}

}  // namespace
}  // namespace scat::serve
