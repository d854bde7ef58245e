// scat-train --nproc; see local_ranks.h.
#include "trainer/train/local_ranks.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace scat::train {
namespace {

std::vector<pid_t> g_children;

void Forward(int sig) {
  for (pid_t p : g_children) ::kill(p, sig);
}

// A loopback port that was free a moment ago (the store binds it right after).
StatusOr<int> FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return InternalError(std::string("socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd);
    return InternalError("cannot find a free port: " + err);
  }
  ::close(fd);
  return static_cast<int>(ntohs(a.sin_port));
}

}  // namespace

StatusOr<int> RunLocalRanks(int nproc, const std::vector<std::string>& argv, bool threads_chosen) {
  if (nproc < 1) return InvalidArgumentError("--nproc must be at least 1");
  int port = 0;
  if (const char* p = std::getenv("MASTER_PORT"); p != nullptr && *p != '\0') {
    port = std::atoi(p);
  } else {
    ASSIGN_OR_RETURN(port, FreePort());
  }
  std::vector<std::string> args = argv;
  if (!threads_chosen) {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    args.push_back("--set");
    args.push_back("train.threads=" + std::to_string(std::max(1u, cores / static_cast<unsigned>(nproc))));
  }
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  spdlog::info("--nproc {}: starting {} ranks, store on 127.0.0.1:{}", nproc, nproc, port);
  std::signal(SIGINT, Forward);
  std::signal(SIGTERM, Forward);
  for (int r = 0; r < nproc; ++r) {
    const pid_t pid = ::fork();
    if (pid < 0) {
      Forward(SIGKILL);
      return InternalError(std::string("fork: ") + std::strerror(errno));
    }
    if (pid == 0) {
      ::setenv("RANK", std::to_string(r).c_str(), 1);
      ::setenv("WORLD_SIZE", std::to_string(nproc).c_str(), 1);
      ::setenv("MASTER_ADDR", "127.0.0.1", 1);
      ::setenv("MASTER_PORT", std::to_string(port).c_str(), 1);
      ::execv("/proc/self/exe", cargs.data());
      std::fprintf(stderr, "rank %d: cannot start %s: %s\n", r, cargs[0], std::strerror(errno));
      ::_exit(127);
    }
    g_children.push_back(pid);
  }
  int result = 0;
  for (size_t left = g_children.size(); left > 0; --left) {
    int status = 0;
    pid_t pid;
    do {
      pid = ::waitpid(-1, &status, 0);
    } while (pid < 0 && errno == EINTR);
    if (pid < 0) break;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    int rank = 0;
    for (size_t i = 0; i < g_children.size(); ++i)
      if (g_children[i] == pid) rank = static_cast<int>(i);
    if (code != 0) spdlog::warn("rank {} exited with {}", rank, code);
    if (result == 0) result = code;
  }
  return result;
}

}  // namespace scat::train
