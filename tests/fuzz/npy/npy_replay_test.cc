// The npy fuzz target (fuzz/npy_fuzz.cc) replayed in the ordinary build: real .npy files of
// every supported dtype (written by EncodeNpy, as numpy.save writes them) decode, 1,000
// deterministic mutants of each run through the target, and the two overflows found by
// reading are refused. scripts/fuzz.sh runs the target under libFuzzer with ASan and UBSan.
#include <gtest/gtest.h>

#include "fuzz/mutate.h"
#include "fuzz/npy_fuzz.cc"

namespace scat {
namespace {

std::string Npy(const std::string& descr, const std::string& shape, const std::string& data) {
  std::string header = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  header.resize(((10 + header.size() + 1 + 63) / 64) * 64 - 10 - 1, ' ');
  header += '\n';
  std::string out = "\x93NUMPY\x01";
  out += '\0';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  return out + header + data;
}

TEST(NpyFuzzReplay, SeedsDecodeAndMutantsKeepTheProperties) {
  std::vector<std::string> seeds;
  for (const auto& t : {torch::rand({3, 4}), torch::rand({2, 2}, torch::kDouble), torch::randint(0, 255, {5}, torch::kUInt8),
                        torch::randint(-9, 9, {2, 3}, torch::kInt32), torch::randint(-9, 9, {4}, torch::kLong)}) {
    auto b = EncodeNpy(t);
    ASSERT_TRUE(b.ok()) << b.status();
    seeds.push_back(*b);
  }
  const auto r = fuzz::Replay(seeds, 1000, LLVMFuzzerTestOneInput, [](const std::string& in) { return DecodeNpy(in).ok(); });
  ASSERT_EQ(r.failed, 0);
  EXPECT_EQ(r.total, 5000);
  EXPECT_GT(r.accepted, 0);
  EXPECT_LT(r.accepted, r.total);
}

TEST(NpyFuzzReplay, OverflowingShapesAreDataLoss) {
  auto wrap = DecodeNpy(Npy("<f4", "(4294967296, 4294967296)", ""));  // 2^64 elements wrap to 0
  ASSERT_FALSE(wrap.ok());
  EXPECT_EQ(wrap.status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(wrap.status().message(), "npy: the shape overflows");
  auto digits = DecodeNpy(Npy("<f4", "(99999999999999999999999,)", ""));  // std::stoll would throw
  ASSERT_FALSE(digits.ok());
  EXPECT_EQ(digits.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(digits.status().message().find("is too large"), std::string::npos) << digits.status();
  // An empty array decodes and encodes without handing memcpy the empty tensor's null pointer
  // (UBSan, found by the libFuzzer run).
  auto empty = DecodeNpy(Npy("<u2", "(0,)", ""));
  ASSERT_TRUE(empty.ok()) << empty.status();
  EXPECT_EQ(empty->numel(), 0);
  auto empty_f = DecodeNpy(Npy("<f4", "(0, 3)", ""));
  ASSERT_TRUE(empty_f.ok()) << empty_f.status();
  EXPECT_EQ(empty_f->sizes(), (std::vector<int64_t>{0, 3}));
  ASSERT_TRUE(EncodeNpy(*empty_f).ok());
  auto fine = DecodeNpy(Npy("<f4", "(2,)", std::string(8, '\0')));
  ASSERT_TRUE(fine.ok()) << fine.status();
  EXPECT_EQ(fine->numel(), 2);
}

}  // namespace
}  // namespace scat
