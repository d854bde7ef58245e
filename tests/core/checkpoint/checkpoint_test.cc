#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <random>

#include "core/checkpoint/checkpoint.h"
#include "core/checkpoint/model_checkpoint.h"
#include "core/io/file.h"
#include "core/util/sha256.h"
#include "tests/test_util.h"

namespace scat {
namespace {
namespace fs = std::filesystem;
using testing::TempDir;

Architecture Small(int layers = 18) {
  Architecture a;
  a.num_layers = layers;
  a.width = 64;
  a.height = 64;
  a.kappa = 0.7;
  a.kappa_form = KappaForm::kPerLevel;
  return a;
}

Checkpoint SmallCheckpoint(bool pose = true) {
  torch::manual_seed(7);
  CheckpointMetadata m;
  m.training_mode = "scat";
  m.hyperparameters = {{"epsilon", 135.0}, {"buffer", {{"size", 4}}}};
  m.data = {{"dataset", "tinycity"}};
  m.evaluation = {{"clean", {{"abs_rel", 0.123}}}};
  m.depth_scale = 26.5;
  return CheckpointFromModel(m, DepthNet(Small()), pose ? PoseNet(18) : PoseNet(nullptr));
}

TEST(CheckpointTest, RoundTripIsBitExactWithMetadata) {
  TempDir dir;
  Checkpoint c = SmallCheckpoint();
  ASSERT_TRUE(WriteCheckpoint(dir / "m.ckpt", c).ok());
  auto back = ReadCheckpoint(dir / "m.ckpt");
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->tensors.size(), c.tensors.size());
  for (size_t i = 0; i < c.tensors.size(); ++i) {
    EXPECT_EQ(back->tensors[i].first, c.tensors[i].first);
    EXPECT_TRUE(torch::equal(back->tensors[i].second, c.tensors[i].second)) << c.tensors[i].first;
  }
  const auto& m = back->metadata;
  EXPECT_EQ(m.architecture.kappa, 0.7);
  EXPECT_EQ(m.architecture.kappa_form, KappaForm::kPerLevel);
  EXPECT_EQ(m.architecture.width, 64);
  EXPECT_TRUE(m.has_pose);
  EXPECT_EQ(m.training_mode, "scat");
  EXPECT_EQ(m.hyperparameters["buffer"]["size"], 4);
  EXPECT_EQ(m.evaluation["clean"]["abs_rel"], 0.123);
  EXPECT_EQ(m.depth_scale, 26.5);
  EXPECT_EQ(m.project_version, SCAT_VERSION);
  EXPECT_EQ(m.weights_sha256.size(), 64u);
  EXPECT_FALSE(m.created_at.empty());
  // Writing the same checkpoint again yields identical weights and checksum.
  auto bytes1 = EncodeCheckpoint(*back), bytes2 = EncodeCheckpoint(*back);
  EXPECT_EQ(*bytes1, *bytes2);
}

TEST(CheckpointTest, LoadedModelComputesTheSameFunction) {
  TempDir dir;
  torch::manual_seed(8);
  DepthNet net(Small());
  net->eval();
  CheckpointMetadata m;
  ASSERT_TRUE(SaveModel(dir / "m.ckpt", m, net, nullptr).ok());
  auto b = LoadModel(dir / "m.ckpt", torch::kCPU);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_FALSE(b->pose);
  auto x = torch::rand({1, 3, 64, 64});
  torch::NoGradGuard ng;
  EXPECT_TRUE(torch::equal(net->forward(x)[0], b->depth->forward(x)[0]));
}

// Empty tensors (a zero-sized dimension) round-trip: no bytes are copied from or to their null
// data pointer (the twin of the npy reader's fault, docs/hardening.md).
TEST(CheckpointTest, EmptyTensorsRoundTrip) {
  Checkpoint c;
  c.tensors = {{"a", torch::zeros({0}, torch::kFloat)}, {"b", torch::zeros({3, 0, 2}, torch::kLong)},
               {"c", torch::arange(4, torch::kFloat)}};
  auto bytes = EncodeCheckpoint(c);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  auto back = DecodeCheckpoint(*bytes);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->tensors.size(), 3u);
  EXPECT_EQ(back->tensors[0].second.sizes(), (std::vector<int64_t>{0}));
  EXPECT_EQ(back->tensors[1].second.sizes(), (std::vector<int64_t>{3, 0, 2}));
  EXPECT_EQ(back->tensors[1].second.scalar_type(), torch::kLong);
  EXPECT_TRUE(torch::equal(back->tensors[2].second, torch::arange(4, torch::kFloat)));
}

class CheckpointRejectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto b = EncodeCheckpoint(SmallCheckpoint(false));
    ASSERT_TRUE(b.ok());
    bytes_ = *b;
  }
  Status Load(const std::string& bytes) {
    std::string p = dir_ / "x.ckpt";
    EXPECT_TRUE(WriteFileAtomic(p, bytes).ok());
    auto r = LoadModel(p, torch::kCPU);
    return r.status();
  }
  TempDir dir_;
  std::string bytes_;
};

TEST_F(CheckpointRejectionTest, Truncated) {
  for (size_t n : {bytes_.size() - 1, bytes_.size() / 2, size_t{30}, size_t{12}}) {
    Status s = Load(bytes_.substr(0, n));
    EXPECT_EQ(s.code(), StatusCode::kDataLoss) << n << ": " << s;
    EXPECT_NE(s.message().find("truncated"), std::string::npos) << s;
  }
}

// Truncation at 20 offsets spread over the whole file (the header, the padding, every part
// of the payload, the trailer) and 100 random single-bit flips anywhere: each file is refused
// with DATA_LOSS, never loaded (issue "Hardening": nothing a damaged file holds is used).
TEST_F(CheckpointRejectionTest, TwentyTruncationsAndAHundredBitFlipsAreAllDataLoss) {
  for (int i = 0; i < 20; ++i) {
    const size_t n = bytes_.size() * static_cast<size_t>(i) / 20 + static_cast<size_t>(i);  // 0 ... size - size/20 + 19
    Status s = Load(bytes_.substr(0, std::min(n, bytes_.size() - 1)));
    EXPECT_EQ(s.code(), i == 0 ? StatusCode::kInvalidArgument : StatusCode::kDataLoss) << "truncated at " << n << ": " << s;
  }
  std::mt19937_64 rng(42);
  for (int i = 0; i < 100; ++i) {
    std::string b = bytes_;
    const size_t at = std::uniform_int_distribution<size_t>(0, b.size() - 1)(rng);
    b[at] = static_cast<char>(b[at] ^ (1 << (rng() % 8)));
    Status s = Load(b);
    // A flip in the magic makes it "not a checkpoint", one in the version field an unknown
    // version; everywhere else the checksum (or the trailer magic) refuses it.
    if (at < 8) {
      EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << "flip at " << at << ": " << s;
    } else if (at < 12) {
      EXPECT_EQ(s.code(), StatusCode::kUnimplemented) << "flip at " << at << ": " << s;
    } else {
      EXPECT_EQ(s.code(), StatusCode::kDataLoss) << "flip at " << at << ": " << s;
    }
  }
}

// A container around SmallCheckpoint's metadata (no weights digest) and the given tensor
// index, with an empty payload and a valid checksum: what reaches the index parser.
std::string WithTensorIndex(const std::string& tensors) {
  auto meta = nlohmann::json::parse(R"({"metadata":)" + SmallCheckpoint(false).metadata.ToJson().dump() +
                                    R"(,"tensors":)" + tensors + "}");
  meta["metadata"]["weights_sha256"] = "";
  const std::string h = meta.dump();
  std::string b = "SCATCKPT";
  auto put = [&b](uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  put(1, 4);
  put(0, 4);
  put(h.size(), 8);
  b += h;
  b.resize((b.size() + 63) / 64 * 64, '\0');
  b += "SCATSUM1" + Sha256Raw(b);
  return b;
}

// A tensor whose shape's product overflows 64 bits (2^32 x 2^32 wraps to 0 = its nbytes) is
// refused instead of reaching torch::empty (found by reading for the checkpoint fuzz target).
TEST_F(CheckpointRejectionTest, ShapeProductOverflowIsDataLoss) {
  auto c = DecodeCheckpoint(WithTensorIndex(
      R"([{"name":"depth.x","dtype":"float32","shape":[4294967296,4294967296],"offset":0,"nbytes":0}])"));
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(c.status().message(), "checkpoint: the shape of 'depth.x' overflows");
}

// Found by the 10-minute checkpoint fuzzer (fuzz/known/checkpoint_shape_float_to_size.bin): an
// index entry's nbytes of 8.44e117 reached get<size_t>(), an undefined float-to-integer
// conversion. Shapes, offsets and sizes must be JSON integers.
TEST_F(CheckpointRejectionTest, IndexNumbersThatAreNotIntegersAreDataLoss) {
  const std::string entry = R"({"name":"depth.x","dtype":"float32",)";
  const std::pair<std::string, std::string> cases[] = {
      {R"("shape":[2],"offset":0,"nbytes":8.44444e117})", "checkpoint: offset and nbytes of 'depth.x' must be non-negative integers"},
      {R"("shape":[2],"offset":1.5,"nbytes":8})", "checkpoint: offset and nbytes of 'depth.x' must be non-negative integers"},
      {R"("shape":[2],"offset":-8,"nbytes":8})", "checkpoint: offset and nbytes of 'depth.x' must be non-negative integers"},
      {R"("shape":[2.0],"offset":0,"nbytes":8})", "checkpoint: a dimension of 'depth.x' is not an integer: 2.0"},
      {R"("shape":[1e300],"offset":0,"nbytes":8})", "checkpoint: a dimension of 'depth.x' is not an integer: 1e+300"},
      {R"("shape":["2"],"offset":0,"nbytes":8})", "checkpoint: a dimension of 'depth.x' is not an integer: \"2\""},
      {R"("shape":[-2],"offset":0,"nbytes":8})", "checkpoint: negative dimension in 'depth.x'"},
      {R"("shape":2,"offset":0,"nbytes":8})", "checkpoint: the shape of 'depth.x' is not a list"},
  };
  for (const auto& [fields, message] : cases) {
    auto c = DecodeCheckpoint(WithTensorIndex("[" + entry + fields + "]"));
    ASSERT_FALSE(c.ok()) << fields;
    EXPECT_EQ(c.status().code(), StatusCode::kDataLoss) << fields;
    EXPECT_EQ(c.status().message(), message) << fields;
  }
  auto bytes = ReadFile("fuzz/known/checkpoint_shape_float_to_size.bin");
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  EXPECT_EQ(DecodeCheckpoint(*bytes).status().code(), StatusCode::kDataLoss);
  // An index of integers still reads: 2 floats at offset 0 would lie outside the empty payload.
  EXPECT_EQ(DecodeCheckpoint(WithTensorIndex("[" + entry + R"("shape":[0],"offset":0,"nbytes":0}])")).status().code(),
            StatusCode::kOk);
}

TEST_F(CheckpointRejectionTest, CorruptedByteIsChecksumMismatch) {
  std::string b = bytes_;
  b[b.size() / 2] ^= 0x40;
  Status s = Load(b);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_NE(s.message().find("checksum mismatch"), std::string::npos) << s;
}

TEST_F(CheckpointRejectionTest, UnknownVersion) {
  std::string b = bytes_;
  b[8] = 9;
  Status s = Load(b);
  EXPECT_EQ(s.code(), StatusCode::kUnimplemented);
  EXPECT_NE(s.message().find("version 9"), std::string::npos) << s;
}

TEST_F(CheckpointRejectionTest, NotACheckpoint) {
  Status s = Load("PK\x03\x04 this is a zip, not a checkpoint");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("not a scatdepth checkpoint"), std::string::npos);
}

TEST_F(CheckpointRejectionTest, WeightsThatDoNotFitTheArchitecture) {
  Checkpoint c = SmallCheckpoint(false);
  c.metadata.architecture.num_layers = 50;  // declares R50, holds R18 weights
  Status s = Load(*EncodeCheckpoint(c));
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("do not fit the declared architecture"), std::string::npos) << s;

  Checkpoint extra = SmallCheckpoint(false);
  extra.tensors.emplace_back("depth.decoder.bogus", torch::zeros({2}));
  s = Load(*EncodeCheckpoint(extra));
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("unexpected tensor 'depth.decoder.bogus'"), std::string::npos) << s;

  Checkpoint missing = SmallCheckpoint(false);
  missing.tensors.pop_back();
  s = Load(*EncodeCheckpoint(missing));
  EXPECT_NE(s.message().find("missing tensor"), std::string::npos) << s;
}

TEST_F(CheckpointRejectionTest, NonFiniteWeights) {
  Checkpoint c = SmallCheckpoint(false);
  c.tensors[3].second = c.tensors[3].second.clone();
  c.tensors[3].second.view(-1)[0] = std::numeric_limits<float>::quiet_NaN();
  Status s = Load(*EncodeCheckpoint(c));
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("non-finite"), std::string::npos) << s;
}

TEST(CheckpointTest, FailedWriteLeavesThePreviousFileIntact) {
  TempDir dir;
  Checkpoint good = SmallCheckpoint(false);
  ASSERT_TRUE(WriteCheckpoint(dir / "m.ckpt", good).ok());
  auto before = ReadFile(dir / "m.ckpt");
  Checkpoint bad = good;
  bad.tensors.emplace_back("train.undefined", torch::Tensor());
  Status s = WriteCheckpoint(dir / "m.ckpt", bad);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(*ReadFile(dir / "m.ckpt"), *before);
  int n = 0;
  for (auto& e : fs::directory_iterator(dir.path())) { (void)e; ++n; }
  EXPECT_EQ(n, 1) << "a temp file was left behind";
}

TEST(CheckpointTest, UnknownMetadataVersionIsUnimplemented) {
  auto j = SmallCheckpoint(false).metadata.ToJson();
  j["format_version"] = 7;
  EXPECT_EQ(CheckpointMetadata::FromJson(j).status().code(), StatusCode::kUnimplemented);
  j["format_version"] = 1;
  j["architecture"].erase("kappa");
  EXPECT_EQ(CheckpointMetadata::FromJson(j).status().code(), StatusCode::kInvalidArgument);
}

// Found by the 10-minute checkpoint fuzzer (fuzz/known/checkpoint_metadata_float_to_int.bin):
// num_layers 1.87e29 reached an undefined float-to-int conversion. Integer fields must be
// integers that fit 32 bits.
TEST(CheckpointTest, MetadataIntegersThatAreFloatsOrHugeAreRefused) {
  using nlohmann::json;
  auto j = SmallCheckpoint(false).metadata.ToJson();
  for (const json& bad : {json(1.86667e29), json(18.5), json(int64_t{1} << 40), json(uint64_t{1} << 63), json("18")}) {
    auto k = j;
    k["architecture"]["num_layers"] = bad;
    auto m = CheckpointMetadata::FromJson(k);
    EXPECT_EQ(m.status().code(), StatusCode::kInvalidArgument) << bad.dump();
  }
  auto k = j;
  k["architecture"]["width"] = 1.86667e29;
  EXPECT_EQ(CheckpointMetadata::FromJson(k).status().message(),
            "checkpoint metadata: width must be an integer that fits 32 bits, got 1.86667e+29");
  auto bytes = ReadFile("fuzz/known/checkpoint_metadata_float_to_int.bin");
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  EXPECT_FALSE(DecodeCheckpoint(*bytes).ok());  // refused, with no undefined behaviour on the way
  EXPECT_TRUE(CheckpointMetadata::FromJson(j).ok());  // the real metadata still reads
}

TEST(DeviceTest, ParseDevice) {
  EXPECT_TRUE(ParseDevice("cpu").ok());
  EXPECT_EQ(ParseDevice("tpu:7").status().code(), StatusCode::kInvalidArgument);
  if (!torch::cuda::is_available()) {
    EXPECT_EQ(ParseDevice("cuda").status().code(), StatusCode::kUnavailable);
  }
}

}  // namespace
}  // namespace scat
