// End to end on the real binaries: scat-serve on a free loopback port (with the live probe
// on a canary folder), scat-client and the Python client against it, /metrics scraped and
// checked with promtool, SIGTERM -> exit 0; and Debian's Prometheus server scraping it.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "core/io/npy.h"
#include "tests/test_util.h"

extern char** environ;

namespace scat {
namespace {

namespace fs = std::filesystem;
using testing::BinDir;
using testing::TempDir;

struct Outcome {
  int code;
  std::string output;
};

Outcome Shell(const std::string& cmd) {
  Outcome r{-1, ""};
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string ReadText(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

using scat::testing::HttpGet;

class ServeClientE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    bin_ = BinDir();
    for (const char* b : {"scat-serve", "scat-client", "scat-init-model"})
      if (!fs::exists(bin_ + "/" + b)) GTEST_SKIP() << bin_ << "/" << b << " is not built";
    model_ = tmp_ / "tiny.ckpt";
    ASSERT_EQ(Shell(bin_ + "/scat-init-model --output " + model_ + " --width 128 --height 64 --seed 3").code, 0);
    cv::Mat img(96, 160, CV_8UC3);
    cv::randu(img, 0, 255);
    frame_ = tmp_ / "frame.png";
    ASSERT_TRUE(cv::imwrite(frame_, img));
    log_ = tmp_ / "serve.log";
    const std::string canaries = tmp_ / "canaries";
    fs::create_directories(canaries);
    fs::copy_file(frame_, canaries + "/c0.png");
    Launch(log_, {"--probe-interval-seconds", "3600", "--probe-canary-dir", canaries}, &main_);
    if (HasFatalFailure()) return;
    pid_ = main_.pid;
    port_ = main_.port;
    metrics_port_ = main_.metrics_port;
    server_ = "127.0.0.1:" + std::to_string(port_);
  }
  void TearDown() override {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  struct ServeProcess {
    pid_t pid = -1;
    int port = 0, metrics_port = 0;
  };
  // Starts scat-serve on the tiny model with free loopback ports (logging to `log`, with
  // `extra` arguments) and waits until it is ready.
  void Launch(const std::string& log, const std::vector<std::string>& extra, ServeProcess* p) {
    std::vector<std::string> args = {bin_ + "/scat-serve", "--model", model_, "--host", "127.0.0.1", "--port", "0",
                                     "--metrics-host", "127.0.0.1", "--metrics-port", "0", "--warmup-runs", "1",
                                     "--drain-grace-seconds", "5"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    ASSERT_EQ(posix_spawn(&p->pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);

    // The log names the ports it bound ("event=listening address=127.0.0.1:P
    // metrics=http://127.0.0.1:M/metrics ...") and says "event=ready" once the model is warm.
    const std::regex ports(R"(event=listening address=127\.0\.0\.1:(\d+) metrics=http://127\.0\.0\.1:(\d+)/metrics)");
    for (int i = 0; i < 1200; ++i) {
      const std::string text = ReadText(log);
      std::smatch m;
      if (std::regex_search(text, m, ports) && text.find("event=ready") != std::string::npos) {
        p->port = std::stoi(m[1]);
        p->metrics_port = std::stoi(m[2]);
        break;
      }
      int status;
      ASSERT_EQ(::waitpid(p->pid, &status, WNOHANG), 0) << "scat-serve exited:\n" << text;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_GT(p->port, 0) << ReadText(log);
  }

  std::string Client(const std::string& args) { return bin_ + "/scat-client " + args + " --server " + server_; }

  TempDir tmp_;
  std::string bin_, model_, frame_, log_, server_;
  ServeProcess main_;
  pid_t pid_ = -1;
  int port_ = 0, metrics_port_ = 0;
};

TEST_F(ServeClientE2E, ClientsMetricsAndCleanStop) {
  // health: exit 0 only when ready.
  Outcome health = Shell(bin_ + "/scat-client health --server " + server_);
  EXPECT_EQ(health.code, 0) << health.output;
  EXPECT_NE(health.output.find("ready: SERVING"), std::string::npos) << health.output;

  // info
  Outcome info = Shell(bin_ + "/scat-client info --server " + server_);
  EXPECT_EQ(info.code, 0) << info.output;
  EXPECT_NE(info.output.find("model: tiny.ckpt"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("input 128x64"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("precision: fp32"), std::string::npos) << info.output;  // the default

  // estimate: png16 and npy at the frame's size.
  const std::string out = tmp_ / "out";
  Outcome est = Shell(bin_ + "/scat-client estimate --server " + server_ + " --input " + frame_ + " --output " + out +
                  " --format png16,npy,color");
  ASSERT_EQ(est.code, 0) << est.output;
  cv::Mat png = cv::imread(out + "/frame_depth.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_16UC1);
  EXPECT_EQ(png.cols, 160);
  EXPECT_EQ(png.rows, 96);
  auto npy = ReadNpy(out + "/frame.npy");
  ASSERT_TRUE(npy.ok()) << npy.status();
  EXPECT_EQ(npy->sizes(), (std::vector<int64_t>{96, 160}));
  EXPECT_GT(npy->min().item<float>(), 0);
  EXPECT_TRUE(fs::exists(out + "/frame_color.png"));

  // An error prints the status name and message and exits non-zero.
  const std::string junk = tmp_ / "junk.png";
  std::ofstream(junk) << "not a png";
  Outcome bad = Shell(bin_ + "/scat-client estimate --server " + server_ + " --input " + junk + " --output " + out);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.output.find("INVALID_ARGUMENT: cannot decode image"), std::string::npos) << bad.output;

  // stress: the robustness table.
  Outcome stress = Shell(bin_ + "/scat-client stress --server " + server_ + " --input " + frame_ +
                     " --corruptions fog,pixelate --severities 1,2");
  ASSERT_EQ(stress.code, 0) << stress.output;
  EXPECT_NE(stress.output.find("4 cases"), std::string::npos) << stress.output;
  EXPECT_NE(stress.output.find("pixelate"), std::string::npos) << stress.output;
  EXPECT_NE(stress.output.find("mRR"), std::string::npos) << stress.output;

  // stream: a folder of frames as one stream, in order, with fps and latency.
  const std::string frames = tmp_ / "frames";
  fs::create_directories(frames);
  for (int i = 0; i < 3; ++i) fs::copy_file(frame_, frames + "/f" + std::to_string(i) + ".png");
  Outcome stream = Shell(bin_ + "/scat-client stream --server " + server_ + " --input " + frames + " --output " +
                         tmp_ / "streamed" + " --repeat 2");
  ASSERT_EQ(stream.code, 0) << stream.output;
  EXPECT_NE(stream.output.find("stream: 6 frames"), std::string::npos) << stream.output;
  EXPECT_TRUE(fs::exists(tmp_ / "streamed/f2_depth.png"));

  // bench: bounded and self-stopping.
  Outcome bench = Shell(bin_ + "/scat-client bench --server " + server_ + " --synthetic 128x64 --concurrency 2 --requests 6");
  ASSERT_EQ(bench.code, 0) << bench.output;
  EXPECT_NE(bench.output.find("6 ok"), std::string::npos) << bench.output;

  // The Python client with the stubs generated at build time.
  const std::string stubs = fs::path(bin_).parent_path().string() + "/python";
  if (fs::exists("/usr/bin/python3") && fs::exists(stubs + "/scatdepth/v1/depth_service_pb2.py")) {
    const std::string py = "PYTHONPATH=clients/python SCAT_PYTHON_STUBS=" + stubs + " /usr/bin/python3 -m scatdepth_client";
    Outcome pest = Shell(py + " --server " + server_ + " estimate --input " + frame_ + " --output " + tmp_ / "py" +
                     " --format npy");
    EXPECT_EQ(pest.code, 0) << pest.output;
    auto pnpy = ReadNpy(tmp_ / "py/frame.npy");
    ASSERT_TRUE(pnpy.ok()) << pnpy.status();
    EXPECT_LT((*pnpy - *npy).abs().max().item<float>(), 1e-6);  // same server, same model, same frame
    Outcome pstress = Shell(py + " --server " + server_ + " stress --input " + frame_ + " --corruptions fog --severities 1");
    EXPECT_EQ(pstress.code, 0) << pstress.output;
    EXPECT_NE(pstress.output.find("mRR"), std::string::npos) << pstress.output;
    Outcome pbad = Shell(py + " --server " + server_ + " stress --input " + frame_ + " --corruptions smog");
    EXPECT_EQ(pbad.code, 1);
    EXPECT_NE(pbad.output.find("INVALID_ARGUMENT: unknown corruption 'smog'"), std::string::npos) << pbad.output;
  } else {
    ADD_FAILURE() << "no /usr/bin/python3 or no generated stubs in " << stubs;
  }

  // The same client installed as a package: the wheel the build made, into a fresh virtual
  // environment (Debian's grpcio/protobuf through --system-site-packages; no index), run
  // from outside the repository so that only the installed copy can be imported.
  const std::string wheel = fs::path(bin_).parent_path().string() + "/python_dist/scatdepth_client-0.1.0-py3-none-any.whl";
  ASSERT_TRUE(fs::exists(wheel)) << "the build did not make " << wheel << " (target scat_python_wheel)";
  const std::string venv = tmp_ / "venv";
  Outcome mk = Shell("/usr/bin/python3 -m venv --system-site-packages " + venv + " && " + venv +
                     "/bin/pip install --quiet --no-index " + wheel);
  ASSERT_EQ(mk.code, 0) << mk.output;
  Outcome where = Shell("cd " + tmp_.path() + " && " + venv + "/bin/python -c 'import scatdepth_client; print(scatdepth_client.__file__)'");
  ASSERT_EQ(where.code, 0) << where.output;
  EXPECT_NE(where.output.find(venv + "/lib/"), std::string::npos) << where.output;
  Outcome vhealth = Shell("cd " + tmp_.path() + " && " + venv + "/bin/scatdepth-client --server " + server_ + " health");
  EXPECT_EQ(vhealth.code, 0) << vhealth.output;
  Outcome vest = Shell("cd " + tmp_.path() + " && " + venv + "/bin/scatdepth-client --server " + server_ +
                       " estimate --input " + fs::absolute(frame_).string() + " --output " + tmp_ / "venv_out" + " --format npy");
  ASSERT_EQ(vest.code, 0) << vest.output;
  auto vnpy = ReadNpy(tmp_ / "venv_out/frame.npy");
  ASSERT_TRUE(vnpy.ok()) << vnpy.status();
  EXPECT_LT((*vnpy - *npy).abs().max().item<float>(), 1e-6);

  // probe: the live probe's latest result (its one run starts once the server is ready).
  Outcome probe;
  for (int i = 0; i < 200; ++i) {
    probe = Shell(Client("probe"));
    if (probe.code == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(probe.code, 0) << probe.output << ReadText(log_);
  EXPECT_NE(probe.output.find("probe run 1 finished"), std::string::npos) << probe.output;
  EXPECT_NE(probe.output.find("over 1 canary frame(s)"), std::string::npos) << probe.output;
  EXPECT_NE(probe.output.find("12 cases"), std::string::npos) << probe.output;  // 4 corruptions x 3 severities
  EXPECT_NE(probe.output.find("jpeg_compression"), std::string::npos) << probe.output;
  if (fs::exists(stubs + "/scatdepth/v1/depth_service_pb2.py")) {
    Outcome pprobe = Shell("PYTHONPATH=clients/python SCAT_PYTHON_STUBS=" + stubs +
                           " /usr/bin/python3 -m scatdepth_client --server " + server_ + " probe");
    EXPECT_EQ(pprobe.code, 0) << pprobe.output;
    EXPECT_NE(pprobe.output.find("probe run 1 finished"), std::string::npos) << pprobe.output;
    EXPECT_NE(pprobe.output.find("mRR"), std::string::npos) << pprobe.output;
  }

  // /metrics: the real exposition, valid for promtool, counting what we sent.
  const std::string http = HttpGet(metrics_port_, "/metrics");
  ASSERT_EQ(http.rfind("HTTP/1.1 200", 0), 0u) << http.substr(0, 200);
  const std::string body = http.substr(http.find("\r\n\r\n") + 4);
  EXPECT_NE(body.find("scat_requests_total{code=\"INVALID_ARGUMENT\",method=\"Estimate\"} 1"), std::string::npos);
  EXPECT_NE(body.find("scat_stress_tests_total{code=\"OK\"} 2"), std::string::npos);
  EXPECT_NE(body.find("scat_server_ready 1"), std::string::npos);
  EXPECT_NE(body.find("scat_probe_runs_total{result=\"OK\"} 1"), std::string::npos);
  EXPECT_NE(body.find("scat_probe_rr_ratio{corruption=\"fog\"}"), std::string::npos);
  EXPECT_NE(body.find("# TYPE scat_probe_mrr_ratio gauge"), std::string::npos);
  if (fs::exists("/usr/bin/promtool")) {
    const std::string metrics_file = tmp_ / "metrics.txt";
    std::ofstream(metrics_file) << body;
    Outcome check = Shell("/usr/bin/promtool check metrics < " + metrics_file);
    EXPECT_EQ(check.code, 0) << check.output;
  }

  // SIGTERM: drain and exit 0.
  ASSERT_EQ(::kill(pid_, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid_, &status, 0), pid_);
  pid_ = -1;
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << ReadText(log_);
  EXPECT_NE(ReadText(log_).find("event=stopped"), std::string::npos);
}

// What an operator's generic tool sees over server reflection: `buf curl --list-methods` (npm
// @bufbuild/buf, installed by scripts/setup.sh) must describe every service reflection lists
// (it once failed on grpc.health.v1.Health, whose descriptors gRPC's built-in health service
// never registered), and can then call the health service by name.
TEST_F(ServeClientE2E, ReflectionDescribesEveryListedService) {
  Outcome which = Shell("command -v buf");
  if (which.code != 0) GTEST_SKIP() << "no buf on PATH (scripts/setup.sh installs it with npm when npm is there)";
  const std::string buf = "buf curl --protocol grpc --http2-prior-knowledge ";
  const std::string url = "http://" + server_;
  Outcome services = Shell(buf + "--list-services " + url);
  ASSERT_EQ(services.code, 0) << services.output;
  Outcome methods = Shell(buf + "--list-methods " + url);
  ASSERT_EQ(methods.code, 0) << methods.output;
  for (const char* svc : {"grpc.health.v1.Health", "grpc.reflection.v1alpha.ServerReflection", "scatdepth.v1.DepthService"}) {
    EXPECT_NE(services.output.find(svc), std::string::npos) << services.output;
  }
  // Every listed service has its methods listed.
  std::istringstream lines(services.output);
  std::string svc;
  int listed = 0;
  while (std::getline(lines, svc)) {
    if (svc.empty()) continue;
    ++listed;
    EXPECT_NE(methods.output.find(svc + "/"), std::string::npos) << svc << " has no methods in:\n" << methods.output;
  }
  EXPECT_GE(listed, 3);
  for (const char* m : {"grpc.health.v1.Health/Check", "grpc.health.v1.Health/Watch", "scatdepth.v1.DepthService/Estimate",
                        "scatdepth.v1.DepthService/StressTest", "scatdepth.v1.DepthService/GetModelMetadata"}) {
    EXPECT_NE(methods.output.find(m), std::string::npos) << m << " missing from:\n" << methods.output;
  }
  Outcome ready = Shell(buf + "-d '{\"service\":\"scatdepth.v1.DepthService\"}' " + url + "/grpc.health.v1.Health/Check");
  EXPECT_EQ(ready.code, 0) << ready.output;
  EXPECT_NE(ready.output.find("\"SERVING\""), std::string::npos) << ready.output;
}

// Client-side balancing with gRPC's own resolver and policy: `--lb round_robin` over two
// servers sends calls to both; after one stops (SIGTERM, drained), every call still succeeds
// on the other. pick_first (the default) sticks to one.
TEST_F(ServeClientE2E, RoundRobinSpreadsCallsAndRoutesAroundAStoppedServer) {
  ServeProcess second;
  Launch(tmp_ / "serve2.log", {}, &second);
  ASSERT_FALSE(HasFatalFailure());
  const std::string both = "ipv4:127.0.0.1:" + std::to_string(port_) + ",127.0.0.1:" + std::to_string(second.port);
  auto ok_calls = [](int metrics_port) {  // scat_requests_total{method="Estimate",code="OK"}, 0 when absent
    std::istringstream text(HttpGet(metrics_port, "/metrics"));
    std::string line;
    double total = 0;
    while (std::getline(text, line)) {
      if (line.rfind("scat_requests_total{", 0) == 0 && line.find("method=\"Estimate\"") != std::string::npos &&
          line.find("code=\"OK\"") != std::string::npos) {
        total += std::stod(line.substr(line.rfind(' ') + 1));
      }
    }
    return total;
  };
  const std::string bench = bin_ + "/scat-client bench --synthetic 128x64 --concurrency 2 --server " + both;
  Outcome rr = Shell(bench + " --lb round_robin --requests 20");
  ASSERT_EQ(rr.code, 0) << rr.output;
  EXPECT_NE(rr.output.find("20 ok"), std::string::npos) << rr.output;
  const double a = ok_calls(metrics_port_), b = ok_calls(second.metrics_port);
  EXPECT_GE(a, 5) << "first server";
  EXPECT_GE(b, 5) << "second server";
  EXPECT_EQ(a + b, 20);

  Outcome first = Shell(bench + " --lb pick_first --requests 10");
  ASSERT_EQ(first.code, 0) << first.output;
  const double a1 = ok_calls(metrics_port_) - a, b1 = ok_calls(second.metrics_port) - b;
  EXPECT_EQ(a1 + b1, 10);
  EXPECT_TRUE(a1 == 0 || b1 == 0) << "pick_first used both: " << a1 << " and " << b1;

  // The Python client's --lb round_robin: one channel, a folder of 8 frames, both servers get calls.
  const std::string stubs = fs::path(bin_).parent_path().string() + "/python";
  const std::string frames = tmp_ / "rr_frames";
  fs::create_directories(frames);
  for (int i = 0; i < 8; ++i) fs::copy_file(frame_, frames + "/f" + std::to_string(i) + ".png");
  const double a2 = ok_calls(metrics_port_), b2 = ok_calls(second.metrics_port);
  Outcome py = Shell("PYTHONPATH=clients/python SCAT_PYTHON_STUBS=" + stubs + " /usr/bin/python3 -m scatdepth_client --server " +
                     both + " --lb round_robin estimate --input " + frames + " --output " + (tmp_ / "rr_out"));
  ASSERT_EQ(py.code, 0) << py.output;
  const double a3 = ok_calls(metrics_port_) - a2, b3 = ok_calls(second.metrics_port) - b2;
  EXPECT_EQ(a3 + b3, 8);
  EXPECT_GE(a3, 2) << "first server, Python round_robin";
  EXPECT_GE(b3, 2) << "second server, Python round_robin";
  Outcome pybad = Shell("PYTHONPATH=clients/python SCAT_PYTHON_STUBS=" + stubs +
                        " /usr/bin/python3 -m scatdepth_client --server " + server_ + " --lb random health");
  EXPECT_EQ(pybad.code, 2) << pybad.output;  // argparse: invalid choice
  EXPECT_NE(pybad.output.find("--lb"), std::string::npos) << pybad.output;

  ASSERT_EQ(::kill(second.pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(second.pid, &status, 0), second.pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  Outcome after = Shell(bench + " --lb round_robin --requests 12");
  ASSERT_EQ(after.code, 0) << after.output;
  EXPECT_NE(after.output.find("12 ok"), std::string::npos) << after.output;
  EXPECT_EQ(ok_calls(metrics_port_) - a - a1 - a3, 12);

  Outcome bad = Shell(bin_ + "/scat-client health --lb random --server " + server_);
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("--lb"), std::string::npos) << bad.output;
}

TEST_F(ServeClientE2E, PrometheusServerScrapesTheMetricsPort) {
  const std::string prom = "/usr/bin/prometheus";
  if (!fs::exists(prom)) GTEST_SKIP() << "no " << prom << " (scripts/setup.sh installs Debian's prometheus)";
  const int web_port = testing::FreeLoopbackPort();
  const std::string config = tmp_ / "prometheus.yml";
  std::ofstream(config) << "global:\n  scrape_interval: 1s\n  scrape_timeout: 1s\n"
                        << "scrape_configs:\n  - job_name: scatdepth\n    static_configs:\n"
                        << "      - targets: ['127.0.0.1:" << metrics_port_ << "']\n";
  const std::string prom_log = tmp_ / "prometheus.log";
  std::vector<std::string> args = {prom, "--config.file=" + config, "--storage.tsdb.path=" + (tmp_ / "tsdb"),
                                   "--web.listen-address=127.0.0.1:" + std::to_string(web_port)};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, prom_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t prom_pid = -1;
  ASSERT_EQ(posix_spawn(&prom_pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);

  // The target is up once Prometheus has scraped it; then the sample is queryable.
  std::string targets, query;
  bool up = false, ingested = false;
  for (int i = 0; i < 300 && !(up && ingested); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    targets = HttpGet(web_port, "/api/v1/targets");
    up = targets.find("\"health\":\"up\"") != std::string::npos;
    if (!up) continue;
    query = HttpGet(web_port, "/api/v1/query?query=scat_server_ready");
    ingested = query.find("\"__name__\":\"scat_server_ready\"") != std::string::npos;
  }
  ::kill(prom_pid, SIGTERM);
  ::waitpid(prom_pid, nullptr, 0);
  ASSERT_TRUE(up) << targets << "\n" << ReadText(prom_log);
  ASSERT_TRUE(ingested) << query;
  EXPECT_NE(query.find("\"job\":\"scatdepth\""), std::string::npos) << query;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(query, m, std::regex(R"re("value":\[[0-9.]+,"([0-9.]+)"\])re"))) << query;
  EXPECT_EQ(m[1].str(), "1");  // scat_server_ready as Prometheus stored it
}

}  // namespace
}  // namespace scat
