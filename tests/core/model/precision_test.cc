// Precision names and the bf16 fast path of InferenceDepthNet against its fp32 form: the
// disparities agree to bfloat16's few significant bits (8-bit mantissa through 40 layers),
// and come back as float32.
#include "core/model/precision.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <fstream>
#include <sstream>

#include "core/model/inference_depth_net.h"

namespace scat {
namespace {

// The CPUID detection agrees with what the kernel reports (its flags include the OS's
// support of the register state, as the detection checks XCR0).
TEST(PrecisionNamesTest, DetectionAgreesWithTheKernelsCpuFlags) {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, flags;
  while (std::getline(cpuinfo, line))
    if (line.rfind("flags", 0) == 0) {
      flags = " " + line.substr(line.find(':') + 1) + " ";
      break;
    }
  if (flags.empty()) GTEST_SKIP() << "no /proc/cpuinfo flags here";
  const bool kernel = flags.find(" avx512_bf16 ") != std::string::npos || flags.find(" amx_bf16 ") != std::string::npos;
  EXPECT_EQ(CpuHasNativeBf16(), kernel) << flags;
}

TEST(PrecisionNamesTest, ParseAndName) {
  EXPECT_EQ(*ParsePrecision("fp32"), Precision::kFloat32);
  EXPECT_EQ(*ParsePrecision("auto"), CpuHasNativeBf16() ? Precision::kBFloat16 : Precision::kFloat32);
  auto bf16 = ParsePrecision("bf16");
  if (CpuHasNativeBf16()) {
    ASSERT_TRUE(bf16.ok());
    EXPECT_EQ(*bf16, Precision::kBFloat16);
  } else {
    ASSERT_FALSE(bf16.ok());
    EXPECT_EQ(bf16.status().code(), StatusCode::kFailedPrecondition);
    EXPECT_NE(bf16.status().message().find("AVX-512 BF16 or AMX-BF16"), std::string::npos);
  }
  auto bad = ParsePrecision("fp16");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "precision must be fp32, bf16 or auto, got 'fp16'");
  EXPECT_EQ(PrecisionName(Precision::kFloat32), "fp32");
  EXPECT_EQ(PrecisionName(Precision::kBFloat16), "bf16");
}

TEST(InferenceBf16Test, DisparitiesCloseToFp32AndFloat) {
  if (!CpuHasNativeBf16()) GTEST_SKIP() << "this CPU has no native bfloat16 (avx512_bf16 / amx_bf16)";
  torch::manual_seed(4);
  Architecture a;
  a.width = 128;
  a.height = 64;
  DepthNet net(a);
  net->eval();
  const InferenceDepthNet fp32(net, true), bf16(net, true, Precision::kBFloat16);
  EXPECT_EQ(bf16.precision(), Precision::kBFloat16);
  c10::InferenceMode guard;
  const auto x = torch::rand({2, 3, 64, 128});
  const auto ref = fp32.forward(x), got = bf16.forward(x);
  ASSERT_EQ(ref.size(), 4u);
  ASSERT_EQ(got.size(), 4u);
  for (size_t s = 0; s < 4; ++s) {
    EXPECT_EQ(got[s].scalar_type(), torch::kFloat) << s;
    EXPECT_EQ(got[s].sizes(), ref[s].sizes()) << s;
    const double err = (got[s] - ref[s]).abs().max().item<double>();
    EXPECT_LT(err, 2e-2) << "scale " << s;
    EXPECT_GT(err, 0.0) << "scale " << s << ": bf16 gave fp32's exact values";
  }
}

}  // namespace
}  // namespace scat
