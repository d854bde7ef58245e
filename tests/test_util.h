// Helpers shared by the test suites: where ../shared and the built binaries are, temp dirs,
// tensor comparisons.
#pragma once

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace scat::testing {

// ../shared next to the repository (ctest runs from the repo root), or $SCAT_SHARED_DIR.
inline std::string SharedDir() {
  const char* env = std::getenv("SCAT_SHARED_DIR");
  return env ? env : "../shared";
}

inline bool HaveShared(const std::string& sub) { return std::filesystem::exists(SharedDir() + "/" + sub); }

#define SCAT_REQUIRE_SHARED(sub)                                                                  \
  if (!::scat::testing::HaveShared(sub)) {                                                        \
    GTEST_SKIP() << "../shared/" << (sub) << " is absent (a fresh clone has no ../shared); skipping"; \
  }

// build/bin, or $SCAT_BIN_DIR.
inline std::string BinDir() {
  const char* env = std::getenv("SCAT_BIN_DIR");
  return env ? env : "build/bin";
}

// A fresh empty directory, removed by the destructor.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "scat_test_XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// max |a − b| / max |b|: the error relative to the reference's scale.
inline double MaxRelativeError(const torch::Tensor& a, const torch::Tensor& b) {
  auto A = a.detach().to(torch::kCPU, torch::kFloat64).contiguous();
  auto B = b.detach().to(torch::kCPU, torch::kFloat64).contiguous().reshape(A.sizes());
  double scale = B.abs().max().item<double>();
  return (A - B).abs().max().item<double>() / std::max(scale, 1e-30);
}

}  // namespace scat::testing
