// Helpers shared by the test suites: where ../shared and the built binaries are, temp dirs,
// tensor comparisons.
#pragma once

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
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
// A generated block of a docs file, between "<!-- begin NAME (generated ...) -->" and
// "<!-- end NAME -->" lines, must equal `expected`. With SCAT_UPDATE_DOCS=1 in the environment
// a stale block is rewritten instead (the file keeps everything else) and the check passes.
inline ::testing::AssertionResult GeneratedDocsBlockIs(const std::string& path, const std::string& name,
                                                       const std::string& expected) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return ::testing::AssertionFailure() << "cannot read " << path;
  std::string text;
  char buf[65536];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  std::fclose(f);
  const std::string begin_tag = "<!-- begin " + name + " ", end_tag = "<!-- end " + name + " -->";
  const size_t b = text.find(begin_tag);
  const size_t body = b == std::string::npos ? b : text.find('\n', b);
  const size_t e = text.find(end_tag);
  if (b == std::string::npos || body == std::string::npos || e == std::string::npos || e < body)
    return ::testing::AssertionFailure() << path << " has no block '" << name << "'";
  const std::string have = text.substr(body + 1, e - body - 1);
  if (have == expected) return ::testing::AssertionSuccess();
  const char* update = std::getenv("SCAT_UPDATE_DOCS");
  if (update != nullptr && std::string(update) == "1") {
    const std::string out = text.substr(0, body + 1) + expected + text.substr(e);
    const std::string tmp = path + ".tmp";
    std::FILE* w = std::fopen(tmp.c_str(), "wb");
    if (w == nullptr || std::fwrite(out.data(), 1, out.size(), w) != out.size() || std::fclose(w) != 0)
      return ::testing::AssertionFailure() << "cannot write " << tmp;
    std::filesystem::rename(tmp, path);
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "the block '" << name << "' of " << path
                                       << " is stale; rerun with SCAT_UPDATE_DOCS=1 to rewrite it. Expected:\n"
                                       << expected;
}

inline std::string BinDir() {
  const char* env = std::getenv("SCAT_BIN_DIR");
  return env ? env : "build/bin";
}

struct ProcResult {
  int code = -1;       // exit status, −1 when it did not exit normally
  std::string output;  // stdout + stderr
};

// Runs a shell command line and collects its output (stdout + stderr, or only stderr when
// stdout goes to `stdout_file`).
inline ProcResult Exec(const std::string& cmd, const std::string& stdout_file = "") {
  ProcResult r;
  const std::string full = stdout_file.empty() ? cmd + " 2>&1" : cmd + " 2>&1 >" + stdout_file;
  FILE* p = ::popen(full.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// GET http://127.0.0.1:port<path> (HTTP/1.0): the whole response (status line, headers,
// body), empty when the connection fails.
// A free loopback TCP port (bound and released; good enough for a test).
inline int FreeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  EXPECT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  ::close(fd);
  return ntohs(addr.sin_port);
}

inline std::string HttpGet(int port, const std::string& path) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string out;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
    const std::string req = "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
    if (::send(fd, req.data(), req.size(), 0) >= 0) {
      char buf[4096];
      ssize_t n;
      while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) out.append(buf, n);
    }
  }
  ::close(fd);
  return out;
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
