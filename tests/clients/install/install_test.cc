// The installable C++ client: `cmake --install <build> --component client` into a fresh prefix,
// then a tiny program outside the repository built against that copy, once with
// find_package(scatdepth_client CONFIG) and once with pkg-config, and run: it uses the client's
// types and the generated messages, and reports a failed call to a port nothing listens on as
// UNAVAILABLE.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/test_util.h"

namespace scat {
namespace {
namespace fs = std::filesystem;

const char* kProgram = R"(#include <iostream>
#include "clients/cpp/depth_client.h"
int main() {
  scat::client::ClientOptions o;
  o.server = "127.0.0.1:1";  // nothing listens there
  o.timeout_seconds = 2;
  scat::client::DepthClient client(o);
  scat::client::pb::GetModelMetadataResponse meta;
  grpc::Status s = client.GetModelMetadata(&meta);
  std::cout << "call: " << scat::client::StatusCodeName(s.error_code()) << "\n";
  return s.error_code() == grpc::StatusCode::UNAVAILABLE ? 0 : 1;
}
)";

TEST(ClientInstall, OutOfTreeProgramBuildsWithFindPackageAndPkgConfig) {
  const fs::path build = fs::path(testing::BinDir()).parent_path();
  if (!fs::exists(build / "CMakeCache.txt")) GTEST_SKIP() << "no build tree at " << build;
  testing::TempDir tmp;
  const std::string prefix = tmp / "prefix";
  auto install = testing::Exec("cmake --install " + build.string() + " --component client --prefix " + prefix);
  ASSERT_EQ(install.code, 0) << install.output;
  for (const char* f : {"lib/libscat_clients.a", "lib/libscat_proto.a", "include/scatdepth_client/clients/cpp/depth_client.h",
                        "include/scatdepth_client/scatdepth/v1/depth_service.grpc.pb.h",
                        "include/scatdepth_client/grpc/health/v1/health.pb.h",
                        "lib/cmake/scatdepth_client/scatdepth_clientConfig.cmake",
                        "lib/cmake/scatdepth_client/scatdepth_clientConfigVersion.cmake",
                        "lib/pkgconfig/scatdepth_client.pc"}) {
    EXPECT_TRUE(fs::exists(fs::path(prefix) / f)) << f;
  }
  // Nothing of the server or the trainer comes along.
  EXPECT_FALSE(fs::exists(fs::path(prefix) / "bin"));

  const fs::path app = tmp / "app";
  fs::create_directories(app);
  std::ofstream(app / "main.cc") << kProgram;
  std::ofstream(app / "CMakeLists.txt") << "cmake_minimum_required(VERSION 3.16)\nproject(app CXX)\n"
                                           "set(CMAKE_CXX_STANDARD 17)\n"
                                           "find_package(scatdepth_client 0.1 CONFIG REQUIRED)\n"
                                           "add_executable(app main.cc)\n"
                                           "target_link_libraries(app PRIVATE scatdepth::client)\n";
  auto configure = testing::Exec("cmake -S " + app.string() + " -B " + (app / "build").string() +
                                 " -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=" + prefix);
  ASSERT_EQ(configure.code, 0) << configure.output;
  auto compile = testing::Exec("cmake --build " + (app / "build").string());
  ASSERT_EQ(compile.code, 0) << compile.output;
  auto run = testing::Exec((app / "build" / "app").string());
  EXPECT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("call: UNAVAILABLE"), std::string::npos) << run.output;

  // A version the package does not satisfy is refused.
  std::ofstream(app / "CMakeLists.txt") << "cmake_minimum_required(VERSION 3.16)\nproject(app CXX)\n"
                                           "find_package(scatdepth_client 2.0 CONFIG REQUIRED)\n";
  auto too_new = testing::Exec("cmake -S " + app.string() + " -B " + (app / "build2").string() + " -DCMAKE_PREFIX_PATH=" + prefix);
  EXPECT_NE(too_new.code, 0);

  // pkg-config, relocated to where the .pc file lies.
  auto pc = testing::Exec("PKG_CONFIG_PATH=" + prefix + "/lib/pkgconfig pkg-config --define-prefix --cflags --libs scatdepth_client");
  if (pc.code != 0) GTEST_SKIP() << "pkg-config failed (is it installed?): " << pc.output;
  std::string flags = pc.output;
  while (!flags.empty() && (flags.back() == '\n' || flags.back() == ' ')) flags.pop_back();
  auto gxx = testing::Exec("c++ -std=c++17 -O1 " + (app / "main.cc").string() + " -o " + (app / "app_pc").string() + " " + flags);
  ASSERT_EQ(gxx.code, 0) << flags << "\n" << gxx.output;
  auto run_pc = testing::Exec((app / "app_pc").string());
  EXPECT_EQ(run_pc.code, 0) << run_pc.output;
  EXPECT_NE(run_pc.output.find("call: UNAVAILABLE"), std::string::npos) << run_pc.output;
}

}  // namespace
}  // namespace scat
