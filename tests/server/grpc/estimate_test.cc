// Estimate over real gRPC on a loopback port: outputs, sizes, stats, and every input error
// with its status code and message.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cstring>

#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {

using namespace testing;

class EstimateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerOptions o = TestOptions();
    o.max_pixels = 100000;
    server_ = DepthServer::Create(o, FakeLoader(model_)).value();
    ASSERT_TRUE(server_->LoadInitialModel().ok());
    stub_ = pb::DepthService::NewStub(Connect(*server_));
  }
  grpc::Status Call(const pb::EstimateRequest& req, pb::EstimateResponse* resp) {
    auto ctx = Ctx();
    return stub_->Estimate(ctx.get(), req, resp);
  }
  void ExpectError(const pb::EstimateRequest& req, grpc::StatusCode code, const std::string& message_part) {
    pb::EstimateResponse resp;
    grpc::Status s = Call(req, &resp);
    EXPECT_EQ(s.error_code(), code) << s.error_message();
    EXPECT_NE(s.error_message().find(message_part), std::string::npos) << s.error_message();
  }
  std::shared_ptr<FakeDepthModel> model_ = std::make_shared<FakeDepthModel>(0.5f);
  std::unique_ptr<DepthServer> server_;
  std::unique_ptr<pb::DepthService::Stub> stub_;
};

TEST_F(EstimateTest, RawFrameGivesFloatDepthAtTheFrameSize) {
  pb::EstimateRequest req = RawRequest(200, 60);
  req.mutable_options()->set_request_id("frame-7");
  pb::EstimateResponse resp;
  ASSERT_TRUE(Call(req, &resp).ok());
  EXPECT_EQ(resp.width(), 200u);
  EXPECT_EQ(resp.height(), 60u);
  EXPECT_EQ(resp.output_format(), pb::OUTPUT_FORMAT_FLOAT32);
  ASSERT_EQ(resp.depth().size(), 200u * 60u * 4u);
  float first;
  std::memcpy(&first, resp.depth().data(), 4);
  const double expected = DepthOfDisparity(0.5);
  EXPECT_NEAR(first, expected, 1e-5);
  EXPECT_NEAR(resp.stats().median(), expected, 1e-5);
  EXPECT_NEAR(resp.stats().min(), expected, 1e-5);
  EXPECT_NEAR(resp.stats().max(), expected, 1e-5);
  EXPECT_EQ(resp.request_id(), "frame-7");
  EXPECT_EQ(resp.model().model_id(), "fake.ckpt");
  EXPECT_EQ(resp.model().version(), "fa4efa4efa4e");
  EXPECT_EQ(resp.model().training_mode(), "fake");
  EXPECT_EQ(resp.timings().batch_size(), 1u);
  EXPECT_GE(resp.timings().total_seconds(), resp.timings().inference_seconds());
}

TEST_F(EstimateTest, ScaleAndPng16Output) {
  pb::EstimateRequest req = RawRequest(200, 60);
  req.mutable_options()->set_scale(0.5f);
  req.mutable_options()->set_output_format(pb::OUTPUT_FORMAT_PNG16);
  pb::EstimateResponse resp;
  ASSERT_TRUE(Call(req, &resp).ok());
  EXPECT_EQ(resp.width(), 100u);
  EXPECT_EQ(resp.height(), 30u);
  cv::Mat png = cv::imdecode(std::vector<uchar>(resp.depth().begin(), resp.depth().end()), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_16UC1);
  EXPECT_EQ(png.cols, 100);
  EXPECT_EQ(png.at<uint16_t>(5, 5), static_cast<uint16_t>(std::lround(DepthOfDisparity(0.5) * 256)));
}

TEST_F(EstimateTest, EncodedPngAndColourOutput) {
  cv::Mat img(48, 96, CV_8UC3, cv::Scalar(10, 200, 30));
  std::vector<uchar> png;
  cv::imencode(".png", img, png);
  pb::EstimateRequest req;
  req.mutable_image()->set_encoded(std::string(png.begin(), png.end()));
  req.mutable_options()->set_output_format(pb::OUTPUT_FORMAT_COLOR_PNG);
  pb::EstimateResponse resp;
  ASSERT_TRUE(Call(req, &resp).ok());
  cv::Mat color = cv::imdecode(std::vector<uchar>(resp.depth().begin(), resp.depth().end()), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(color.type(), CV_8UC3);
  EXPECT_EQ(color.cols, 96);
  EXPECT_EQ(color.rows, 48);
}

TEST_F(EstimateTest, UndecodableImage) {
  pb::EstimateRequest req;
  req.mutable_image()->set_encoded("this is not an image");
  ExpectError(req, grpc::StatusCode::INVALID_ARGUMENT, "cannot decode image");
}

TEST_F(EstimateTest, MissingImage) {
  ExpectError(pb::EstimateRequest(), grpc::StatusCode::INVALID_ARGUMENT, "request has no image");
}

TEST_F(EstimateTest, WrongRawSize) {
  pb::EstimateRequest req = RawRequest(100, 50);
  req.mutable_image()->mutable_raw()->mutable_data()->resize(100 * 50 * 3 - 1);
  ExpectError(req, grpc::StatusCode::INVALID_ARGUMENT,
              "raw image of 100x50 with stride 300 needs 15000 bytes, got 14999");
}

TEST_F(EstimateTest, RawStrideBelowRowSize) {
  pb::EstimateRequest req = RawRequest(100, 50);
  req.mutable_image()->mutable_raw()->set_stride(200);
  ExpectError(req, grpc::StatusCode::INVALID_ARGUMENT, "stride 200 is below width x 3 = 300");
}

TEST_F(EstimateTest, RawWithoutPixelFormat) {
  pb::EstimateRequest req = RawRequest(100, 50);
  req.mutable_image()->mutable_raw()->set_format(pb::PIXEL_FORMAT_UNSPECIFIED);
  ExpectError(req, grpc::StatusCode::INVALID_ARGUMENT, "PIXEL_FORMAT_RGB8 or PIXEL_FORMAT_BGR8");
}

TEST_F(EstimateTest, TooManyPixelsRaw) {
  ExpectError(RawRequest(400, 300), grpc::StatusCode::OUT_OF_RANGE,
              "frame of 400x300 = 120000 pixels is over the limit of 100000");
}

TEST_F(EstimateTest, TooManyPixelsEncoded) {
  cv::Mat img(300, 400, CV_8UC3, cv::Scalar(1, 2, 3));
  std::vector<uchar> png;
  cv::imencode(".png", img, png);
  pb::EstimateRequest req;
  req.mutable_image()->set_encoded(std::string(png.begin(), png.end()));
  pb::EstimateResponse resp;
  grpc::Status s = Call(req, &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::OUT_OF_RANGE) << s.error_message();
}

TEST_F(EstimateTest, ScaleOutOfRange) {
  pb::EstimateRequest req = RawRequest(100, 50);
  req.mutable_options()->set_scale(1.5f);
  ExpectError(req, grpc::StatusCode::INVALID_ARGUMENT, "scale must be in (0, 1]");
}

}  // namespace
}  // namespace scat::serve
