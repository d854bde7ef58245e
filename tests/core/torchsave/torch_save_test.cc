// Tests for core/checkpoint/torch_save.h: the real Monodepth2 reference state dicts that
// Python's torch.save wrote (skipped when ../shared is absent), writer round trips, the
// pickle structure the writer emits, and error cases.
#include "core/checkpoint/torch_save.h"

#include <caffe2/serialize/inline_container.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>

#include "core/io/file.h"

namespace scat {
namespace {

namespace fs = std::filesystem;

std::string RefDir() {
  const char* env = std::getenv("SCAT_SHARED_DIR");
  std::string shared = env && *env ? env : "../shared";
  return shared + "/data/monodepth2_reference";
}

#define REQUIRE_REF_DIR()                                                                    \
  if (!fs::is_directory(RefDir())) {                                                        \
    GTEST_SKIP() << "reference data not found at " << RefDir() << " (set SCAT_SHARED_DIR)"; \
  }

// The bytes of a literal, embedded NULs included.
template <size_t N>
std::string B(const char (&s)[N]) {
  return std::string(s, N - 1);
}

fs::path TempDir() { return fs::temp_directory_path() / ("scat_torchsave_" + std::to_string(getpid())); }

std::string TempPath(const std::string& name) {
  fs::create_directories(TempDir());
  return (TempDir() / name).string();
}

class RemoveTempDir : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(TempDir(), ignored);
  }
};
::testing::Environment* const kRemoveTempDir = ::testing::AddGlobalTestEnvironment(new RemoveTempDir);

const torch::Tensor* Find(const TorchSaveFile& f, const std::string& name) {
  for (const auto& [n, t] : f.tensors)
    if (n == name) return &t;
  return nullptr;
}

std::vector<int64_t> Shape(const TorchSaveFile& f, const std::string& name) {
  const torch::Tensor* t = Find(f, name);
  return t ? t->sizes().vec() : std::vector<int64_t>{-1};
}

bool BitEqual(const torch::Tensor& a, const torch::Tensor& b) {
  if (a.scalar_type() != b.scalar_type() || a.sizes() != b.sizes()) return false;
  torch::Tensor ca = a.contiguous(), cb = b.contiguous();
  return ca.nbytes() == cb.nbytes() && (ca.nbytes() == 0 || std::memcmp(ca.data_ptr(), cb.data_ptr(), ca.nbytes()) == 0);
}

// A zip in torch.save's layout whose data.pkl is `pkl`, plus extra records.
std::string MakeZip(const std::string& pkl, const std::vector<std::pair<std::string, std::string>>& extra = {}) {
  std::string zip;
  caffe2::serialize::PyTorchStreamWriter w([&zip](const void* d, size_t n) {
    zip.append(static_cast<const char*>(d), n);
    return n;
  });
  w.writeRecord("data.pkl", pkl.data(), pkl.size());
  for (const auto& [name, bytes] : extra) w.writeRecord(name, bytes.data(), bytes.size());
  w.writeEndOfFile();
  return zip;
}

std::string Record(const std::string& zip, const std::string& name) {
  std::istringstream in(zip);
  caffe2::serialize::PyTorchStreamReader r(&in);
  auto [ptr, size] = r.getRecord(name);
  return std::string(static_cast<const char*>(ptr.get()), size);
}

void ExpectFinite(const TorchSaveFile& f) {
  for (const auto& [name, t] : f.tensors) {
    EXPECT_TRUE(t.is_contiguous()) << name;
    if (t.is_floating_point()) {
      EXPECT_TRUE(torch::isfinite(t).all().item<bool>()) << name;
    }
  }
}

TEST(TorchSaveTest, ReadsEncoder) {
  REQUIRE_REF_DIR();
  auto f = ReadTorchSave(RefDir() + "/encoder.pth");
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->scalars.size(), 3u);
  EXPECT_EQ(f->scalars.at("height"), 192);
  EXPECT_EQ(f->scalars.at("width"), 640);
  EXPECT_EQ(f->scalars.at("use_stereo"), 0);
  ASSERT_EQ(f->tensors.size(), 122u);
  EXPECT_EQ(f->tensors.front().first, "encoder.conv1.weight");
  EXPECT_EQ(f->tensors.back().first, "encoder.fc.bias");
  for (const auto& [name, t] : f->tensors) EXPECT_EQ(name.rfind("encoder.", 0), 0u) << name;
  const torch::Tensor& conv1 = f->tensors.front().second;
  EXPECT_EQ(conv1.sizes().vec(), (std::vector<int64_t>{64, 3, 7, 7}));
  EXPECT_EQ(conv1.scalar_type(), torch::kFloat32);
  const float* p = conv1.data_ptr<float>();
  EXPECT_EQ(p[0], 0.024169921875f);
  EXPECT_EQ(p[1], 0.007537841796875f);
  EXPECT_EQ(p[2], 0.046630859375f);
  EXPECT_NEAR(conv1.to(torch::kFloat64).sum().item<double>(), -5.021121606230736, 1e-9);
  EXPECT_EQ(Shape(*f, "encoder.layer4.1.bn2.running_var"), (std::vector<int64_t>{512}));
  EXPECT_EQ(Shape(*f, "encoder.fc.weight"), (std::vector<int64_t>{1000, 512}));
  const torch::Tensor* bias = Find(*f, "encoder.fc.bias");
  ASSERT_NE(bias, nullptr);
  EXPECT_EQ(bias->data_ptr<float>()[1], -0.043212890625f);
  EXPECT_NEAR(bias->to(torch::kFloat64).sum().item<double>(), -0.30002832412719727, 1e-9);
  const torch::Tensor* nbt = Find(*f, "encoder.bn1.num_batches_tracked");
  ASSERT_NE(nbt, nullptr);
  EXPECT_EQ(nbt->scalar_type(), torch::kInt64);
  EXPECT_EQ(nbt->dim(), 0);
  EXPECT_EQ(nbt->item<int64_t>(), 0);
  ExpectFinite(*f);
}

TEST(TorchSaveTest, ReadsDepthDecoder) {
  REQUIRE_REF_DIR();
  auto f = ReadTorchSave(RefDir() + "/depth.pth");
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_TRUE(f->scalars.empty());
  const std::vector<std::pair<std::string, std::vector<int64_t>>> weights = {
      {"decoder.0.conv.conv", {256, 512, 3, 3}}, {"decoder.1.conv.conv", {256, 512, 3, 3}},
      {"decoder.2.conv.conv", {128, 256, 3, 3}}, {"decoder.3.conv.conv", {128, 256, 3, 3}},
      {"decoder.4.conv.conv", {64, 128, 3, 3}},  {"decoder.5.conv.conv", {64, 128, 3, 3}},
      {"decoder.6.conv.conv", {32, 64, 3, 3}},   {"decoder.7.conv.conv", {32, 96, 3, 3}},
      {"decoder.8.conv.conv", {16, 32, 3, 3}},   {"decoder.9.conv.conv", {16, 16, 3, 3}},
      {"decoder.10.conv", {1, 16, 3, 3}},        {"decoder.11.conv", {1, 32, 3, 3}},
      {"decoder.12.conv", {1, 64, 3, 3}},        {"decoder.13.conv", {1, 128, 3, 3}}};
  ASSERT_EQ(f->tensors.size(), 2 * weights.size());
  for (size_t i = 0; i < weights.size(); ++i) {
    const auto& [prefix, shape] = weights[i];
    EXPECT_EQ(f->tensors[2 * i].first, prefix + ".weight");
    EXPECT_EQ(f->tensors[2 * i].second.sizes().vec(), shape) << prefix;
    EXPECT_EQ(f->tensors[2 * i + 1].first, prefix + ".bias");
    EXPECT_EQ(f->tensors[2 * i + 1].second.sizes().vec(), std::vector<int64_t>{shape[0]}) << prefix;
  }
  ExpectFinite(*f);
}

TEST(TorchSaveTest, ReadsPoseEncoderAndPoseDecoder) {
  REQUIRE_REF_DIR();
  auto enc = ReadTorchSave(RefDir() + "/pose_encoder.pth");
  ASSERT_TRUE(enc.ok()) << enc.status();
  EXPECT_EQ(enc->tensors.size(), 122u);
  EXPECT_TRUE(enc->scalars.empty());
  EXPECT_EQ(enc->tensors.front().first, "encoder.conv1.weight");
  EXPECT_EQ(enc->tensors.front().second.sizes().vec(), (std::vector<int64_t>{64, 6, 7, 7}));
  ExpectFinite(*enc);

  auto pose = ReadTorchSave(RefDir() + "/pose.pth");
  ASSERT_TRUE(pose.ok()) << pose.status();
  const std::vector<std::pair<std::string, std::vector<int64_t>>> want = {
      {"net.0.weight", {256, 512, 1, 1}}, {"net.0.bias", {256}}, {"net.1.weight", {256, 256, 3, 3}},
      {"net.1.bias", {256}},              {"net.2.weight", {256, 256, 3, 3}}, {"net.2.bias", {256}},
      {"net.3.weight", {12, 256, 1, 1}},  {"net.3.bias", {12}}};
  ASSERT_EQ(pose->tensors.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(pose->tensors[i].first, want[i].first);
    EXPECT_EQ(pose->tensors[i].second.sizes().vec(), want[i].second) << want[i].first;
  }
  const torch::Tensor& w3 = pose->tensors[6].second;
  EXPECT_EQ(w3.data_ptr<float>()[0], -0.0027008056640625f);
  EXPECT_NEAR(w3.to(torch::kFloat64).sum().item<double>(), 0.39847269654273987, 1e-9);
  ExpectFinite(*pose);
}

TEST(TorchSaveTest, RewritesARealFileIdentically) {
  REQUIRE_REF_DIR();
  auto a = ReadTorchSave(RefDir() + "/depth.pth");
  ASSERT_TRUE(a.ok()) << a.status();
  std::string path = TempPath("depth_copy.pth");
  ASSERT_TRUE(WriteTorchSave(path, *a).ok());
  auto b = ReadTorchSave(path);
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(a->tensors.size(), b->tensors.size());
  for (size_t i = 0; i < a->tensors.size(); ++i) {
    EXPECT_EQ(a->tensors[i].first, b->tensors[i].first);
    EXPECT_TRUE(BitEqual(a->tensors[i].second, b->tensors[i].second)) << a->tensors[i].first;
  }
}

TorchSaveFile MixedFile() {
  torch::manual_seed(3);
  TorchSaveFile f;
  torch::Tensor nan = torch::randn({5});
  nan[2] = std::nanf("");
  f.tensors = {
      {"f32", torch::randn({3, 4})},
      {"transposed", torch::randn({4, 3}).t()},  // non-contiguous view
      {"sliced", torch::arange(20, torch::kFloat32).view({4, 5}).slice(1, 1, 4)},
      {"f64", torch::randn({2, 3}, torch::kFloat64)},
      {"f16", torch::randn({7}).to(torch::kFloat16)},
      {"bf16", torch::randn({2, 2}).to(torch::kBFloat16)},
      {"i64", torch::tensor({int64_t{-5}, int64_t{1} << 40, int64_t{7}})},
      {"i32", torch::tensor({-1, 2, 3}, torch::kInt32)},
      {"i8", torch::tensor({-128, 0, 127}, torch::kInt8)},
      {"u8", torch::tensor({0, 128, 255}, torch::kUInt8)},
      {"bool", torch::tensor({true, false, true})},
      {"scalar", torch::tensor(3.5)},
      {"empty", torch::empty({0, 5})},
      {"nan", nan},
  };
  f.scalars = {{"height", 192}, {"width", 640}, {"use_stereo", 0}, {"lr", 1e-4},
               {"neg", -3},     {"big", 1099511627776.0}, {"negbig", -1099511627777.0}, {"mid", 70000}};
  return f;
}

TEST(TorchSaveTest, RoundTripIsBitExact) {
  TorchSaveFile in = MixedFile();
  std::string path = TempPath("mixed.pth");
  ASSERT_TRUE(WriteTorchSave(path, in).ok());
  auto out = ReadTorchSave(path);
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->tensors.size(), in.tensors.size());
  for (size_t i = 0; i < in.tensors.size(); ++i) {
    EXPECT_EQ(out->tensors[i].first, in.tensors[i].first);
    EXPECT_TRUE(out->tensors[i].second.is_contiguous());
    EXPECT_TRUE(BitEqual(out->tensors[i].second, in.tensors[i].second)) << in.tensors[i].first;
  }
  EXPECT_EQ(out->scalars, in.scalars);
}

TEST(TorchSaveTest, ManyEntriesSpanSeveralSetItemsBatches) {
  TorchSaveFile in;
  for (int i = 0; i < 2500; ++i) in.tensors.emplace_back("t" + std::to_string(2500 - i), torch::full({1}, i));
  in.scalars["z"] = 1;
  auto bytes = EncodeTorchSave(in);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  std::string pkl = Record(*bytes, "data.pkl");
  size_t batches = 0;  // SETITEMS then MARK for the next batch
  for (size_t at = pkl.find("u(X"); at != std::string::npos; at = pkl.find("u(X", at + 1)) ++batches;
  EXPECT_EQ(batches, 2u);  // 2501 items: 1000 + 1000 + 501
  EXPECT_EQ(pkl.substr(pkl.size() - 2), "u.");
  auto out = DecodeTorchSave(*bytes);
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->tensors.size(), in.tensors.size());
  for (size_t i = 0; i < in.tensors.size(); ++i) {
    ASSERT_EQ(out->tensors[i].first, in.tensors[i].first);
    ASSERT_TRUE(BitEqual(out->tensors[i].second, in.tensors[i].second));
  }
  EXPECT_EQ(out->scalars.at("z"), 1);
}

TEST(TorchSaveTest, WriterEmitsTorchSaveLayout) {
  TorchSaveFile in;
  in.tensors = {{"a.weight", torch::ones({2, 3})}, {"b", torch::zeros({4}, torch::kInt64)}};
  in.scalars = {{"height", 192}, {"lr", 0.5}};
  auto bytes = EncodeTorchSave(in);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  ASSERT_EQ(bytes->substr(0, 4), std::string("PK\x03\x04", 4));
  std::istringstream stream(*bytes);
  caffe2::serialize::PyTorchStreamReader zip(&stream);
  std::vector<std::string> records = zip.getAllRecords();
  std::sort(records.begin(), records.end());
  EXPECT_EQ(records, (std::vector<std::string>{"byteorder", "data.pkl", "data/0", "data/1", "version"}));
  EXPECT_EQ(Record(*bytes, "version"), "3\n");
  EXPECT_EQ(Record(*bytes, "data/0").size(), 6u * 4);
  EXPECT_EQ(Record(*bytes, "data/1"), std::string(32, '\0'));
  std::string pkl = Record(*bytes, "data.pkl");
  EXPECT_EQ(pkl.substr(0, 2), "\x80\x02");
  EXPECT_EQ(pkl.back(), '.');
  EXPECT_EQ(pkl.find(B("ccollections\nOrderedDict\nq\x00)R")), 2u);
  EXPECT_NE(pkl.find("ctorch._utils\n_rebuild_tensor_v2\n"), std::string::npos);
  EXPECT_NE(pkl.find("ctorch\nFloatStorage\n"), std::string::npos);
  EXPECT_NE(pkl.find("ctorch\nLongStorage\n"), std::string::npos);
  EXPECT_NE(pkl.find(B("X\x07\x00\x00\x00storage")), std::string::npos);
  EXPECT_NE(pkl.find(B("X\x03\x00\x00\x00" "cpuK\x06t")), std::string::npos);  // numel 6
  EXPECT_NE(pkl.find(B("(K\x02K\x03t(K\x03K\x01t\x89")), std::string::npos);  // size, stride, False
  EXPECT_NE(pkl.find(B("X\x06\x00\x00\x00heightK\xc0")), std::string::npos);  // an int, not a float
  EXPECT_NE(pkl.find(B("X\x02\x00\x00\x00lrG\x3f\xe0\x00\x00\x00\x00\x00\x00")), std::string::npos);
  EXPECT_EQ(pkl.substr(pkl.size() - 2), "u.");
}

TEST(TorchSaveTest, ReadsPlainDictAndProtocol4Opcodes) {
  // {'a': -1, 'b': 2.5, 'c': True, 'd': 2**36, 'e': 'text', 'f': None} with FRAME, MEMOIZE,
  // SHORT_BINUNICODE, BININT, BINFLOAT, NEWTRUE, LONG1, NONE.
  std::string body = B("}\x94(\x8c\x01" "aJ\xff\xff\xff\xff\x8c\x01" "bG\x40\x04\x00\x00\x00\x00\x00\x00"
                       "\x8c\x01" "c\x88\x8c\x01" "d\x8a\x05\x00\x00\x00\x00\x10"
                       "\x8c\x01" "e\x8c\x04text\x8c\x01" "fNu.");
  std::string frame_len(8, '\0');
  frame_len[0] = static_cast<char>(body.size());
  auto f = DecodeTorchSave(MakeZip("\x80\x04\x95" + frame_len + body));
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_TRUE(f->tensors.empty());
  EXPECT_EQ(f->scalars, (std::map<std::string, double>{{"a", -1}, {"b", 2.5}, {"c", 1}, {"d", 68719476736.0}}));
}

TEST(TorchSaveTest, MissingFileIsNotFound) {
  auto f = ReadTorchSave(TempPath("does_not_exist.pth"));
  EXPECT_EQ(f.status().code(), StatusCode::kNotFound) << f.status();
}

TEST(TorchSaveTest, TruncatedFileIsDataLoss) {
  REQUIRE_REF_DIR();
  auto bytes = ReadFile(RefDir() + "/pose.pth");
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  std::string path = TempPath("truncated.pth");
  ASSERT_TRUE(WriteFileAtomic(path, bytes->substr(0, bytes->size() / 2)).ok());
  auto f = ReadTorchSave(path);
  EXPECT_EQ(f.status().code(), StatusCode::kDataLoss) << f.status();
  for (size_t keep : {size_t{3}, size_t{100}, bytes->size() - 1}) {
    auto g = DecodeTorchSave(bytes->substr(0, keep));
    EXPECT_EQ(g.status().code(), StatusCode::kDataLoss) << keep << ": " << g.status();
  }
}

TEST(TorchSaveTest, LegacyFormatSaysHowToResave) {
  std::string legacy = B("\x80\x02\x8a\x0a\x6c\xfc\x9c\x46\xf9\x20\x6a\xa8\x50\x19.\x80\x02M\xe9\x03.");
  std::string path = TempPath("legacy.pth");
  ASSERT_TRUE(WriteFileAtomic(path, legacy).ok());
  auto f = ReadTorchSave(path);
  EXPECT_EQ(f.status().code(), StatusCode::kInvalidArgument) << f.status();
  EXPECT_NE(f.status().message().find("re-save"), std::string::npos) << f.status();
  EXPECT_NE(f.status().message().find("torch.load('" + path + "', map_location='cpu'), '" + path +
                                      "', _use_new_zipfile_serialization=True)"),
            std::string::npos)
      << f.status();
}

TEST(TorchSaveTest, GarbageIsAnErrorNotACrash) {
  std::mt19937 rng(7);
  std::string real;
  if (fs::is_directory(RefDir())) real = ReadFile(RefDir() + "/pose.pth").value();
  for (int trial = 0; trial < 300; ++trial) {
    std::string bytes(1 + rng() % 4000, '\0');
    for (char& c : bytes) c = static_cast<char>(rng());
    if (trial % 3 == 1) bytes.replace(0, 4, "PK\x03\x04");
    if (trial % 3 == 2 && !real.empty()) {  // a real file with a few bytes flipped
      bytes = real;
      for (int k = 0; k < 8; ++k) bytes[rng() % 2000] = static_cast<char>(rng());
    }
    auto f = DecodeTorchSave(bytes);
    if (trial % 3 != 2) {
      EXPECT_FALSE(f.ok()) << trial;
    }
  }
  // A valid zip holding a real state-dict pickle with a few bytes changed, and the storages.
  std::string zip = EncodeTorchSave(MixedFile()).value();
  std::string good_pkl = Record(zip, "data.pkl");
  std::vector<std::pair<std::string, std::string>> storages;
  for (int i = 0; i < 14; ++i) storages.emplace_back("data/" + std::to_string(i), Record(zip, "data/" + std::to_string(i)));
  for (int trial = 0; trial < 1500; ++trial) {
    std::string pkl = good_pkl;
    for (int k = 0, n = 1 + rng() % 3; k < n; ++k) pkl[rng() % pkl.size()] = static_cast<char>(rng());
    if (trial % 5 == 0) pkl.resize(rng() % pkl.size());
    auto f = DecodeTorchSave(MakeZip(pkl, storages));
    if (f.ok()) {
      for (const auto& [name, t] : f->tensors) EXPECT_TRUE(t.is_contiguous()) << name;
    }
  }
  // A valid zip whose pickle is random bytes.
  for (int trial = 0; trial < 300; ++trial) {
    std::string pkl(1 + rng() % 200, '\0');
    for (char& c : pkl) c = static_cast<char>(rng() % 2 ? rng() : "(}qhKXtRu.s"[rng() % 11]);
    auto f = DecodeTorchSave(MakeZip("\x80\x02" + pkl));
    if (f.ok()) {
      EXPECT_TRUE(f->tensors.empty());
    }
  }
}

// A zip entry that declares more bytes than the whole file is refused before LibTorch's
// getRecord allocates that size (the 1.6 KB input of the 10-minute libFuzzer run of
// 2026-12-24 declares 4 GiB; fuzz/known/). ctest runs the tests in the source root.
TEST(TorchSaveTest, ARecordLargerThanTheFileIsRefusedBeforeAllocation) {
  auto bytes = ReadFile("fuzz/known/torch_save_record_4gib.zip");
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  auto d = DecodeTorchSave(*bytes);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(d.status().message().find("a record declares 4294967295 bytes, more than the whole file"), std::string::npos)
      << d.status();
  // The second 10-minute run's input: a file under 56 bytes whose zip64 locator points past
  // its end (the size check first read out of bounds).
  auto small = ReadFile("fuzz/known/torch_save_zip64_locator_small_file.zip");
  ASSERT_TRUE(small.ok()) << small.status();
  auto e = DecodeTorchSave(*small);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.status().code(), StatusCode::kDataLoss) << e.status();
}

TEST(TorchSaveTest, UnsupportedAndMalformedPickles) {
  auto code = [](const std::string& pkl, const std::vector<std::pair<std::string, std::string>>& extra = {}) {
    return DecodeTorchSave(MakeZip(pkl, extra)).status();
  };
  Status s = code(B("\x80\x02" "c__builtin__\neval\nq\x00."));
  EXPECT_EQ(s.code(), StatusCode::kUnimplemented) << s;
  EXPECT_NE(s.message().find("__builtin__.eval"), std::string::npos) << s;
  s = code("\x80\x02I42\n.");  // protocol-0 INT
  EXPECT_EQ(s.code(), StatusCode::kUnimplemented) << s;
  EXPECT_NE(s.message().find("0x49"), std::string::npos) << s;
  s = code("\x80\x02]K\x01" "a.");  // top level is a list
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s;
  s = code(B("\x80\x02}(X\x01\x00\x00\x00" "a"));  // no STOP
  EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s;
  s = code("\x80\x02h\x05.");  // memo key never set
  EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s;
  // A tensor whose view reaches past its 4-element storage, and one whose storage is absent.
  std::string tensor_pkl = B("\x80\x02}(X\x01\x00\x00\x00" "actorch._utils\n_rebuild_tensor_v2\n("
                             "(X\x07\x00\x00\x00storagectorch\nFloatStorage\nX\x01\x00\x00\x00" "0"
                             "X\x03\x00\x00\x00" "cpuK\x04tQ"
                             "K\x00(K\x05tK\x01\x85\x89}tRu.");
  std::string data(16, '\0');
  s = code(tensor_pkl, {{"data/0", data}});
  EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s;
  s = code(tensor_pkl);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s;
  EXPECT_NE(s.message().find("data/0"), std::string::npos) << s;
  tensor_pkl.replace(tensor_pkl.find("(K\x05t"), 4, "(K\x04t");  // now in bounds
  auto ok = DecodeTorchSave(MakeZip(tensor_pkl, {{"data/0", data}}));
  ASSERT_TRUE(ok.ok()) << ok.status();
  ASSERT_EQ(ok->tensors.size(), 1u);
  EXPECT_TRUE(BitEqual(ok->tensors[0].second, torch::zeros({4})));
}

TEST(TorchSaveTest, WriterRejectsBadInput) {
  TorchSaveFile f;
  f.tensors = {{"x", torch::Tensor()}};
  EXPECT_EQ(EncodeTorchSave(f).status().code(), StatusCode::kInvalidArgument);
  f.tensors = {{"x", torch::ones({1})}, {"x", torch::ones({1})}};
  EXPECT_EQ(EncodeTorchSave(f).status().code(), StatusCode::kInvalidArgument);
  f.tensors = {{"x", torch::ones({1})}};
  f.scalars = {{"x", 1}};
  EXPECT_EQ(EncodeTorchSave(f).status().code(), StatusCode::kInvalidArgument);
  f.scalars.clear();
  f.tensors = {{"sparse", torch::eye(3).to_sparse()}};
  EXPECT_EQ(EncodeTorchSave(f).status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(EncodeTorchSave(TorchSaveFile{}).ok());
  auto empty = DecodeTorchSave(EncodeTorchSave(TorchSaveFile{}).value());
  ASSERT_TRUE(empty.ok()) << empty.status();
  EXPECT_TRUE(empty->tensors.empty() && empty->scalars.empty());
}

}  // namespace
}  // namespace scat
