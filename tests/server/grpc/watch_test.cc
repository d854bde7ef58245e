// Watching the model file: a new checkpoint written over the served file is validated and
// swapped in; a bad one is refused and the old model keeps serving; the file's signature.
// (Each checkpoint is replaced by a rename, as deployments do, so the watcher never sees
// half a file; a copy in place is covered by the one-poll settling.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "server/engine/model_watcher.h"
#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {

using namespace testing;
namespace fs = std::filesystem;

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Replaces `path` the way deployments do: write beside it, then rename over it.
void Replace(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = path.string() + ".new";
  std::ofstream(tmp, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  fs::rename(tmp, path);
}

class WatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(tmp_ / "models");
    WriteTinyCheckpoint(tmp_ / "models/serve.ckpt", 1);
    WriteTinyCheckpoint(tmp_ / "b.ckpt", 2);
    ServerOptions o = TestOptions(tmp_ / "models/serve.ckpt");
    o.watch_interval_seconds = 0.05;
    server_ = DepthServer::Create(o).value();
    ASSERT_TRUE(server_->LoadInitialModel().ok());
    stub_ = pb::DepthService::NewStub(Connect(*server_));
  }
  std::string Version() { return server_->models().Current()->identity.version; }
  double Reloads(const std::string& result) {
    return MetricValue(server_->metrics().Text(), "scat_model_reloads_total{result=\"" + result + "\"}");
  }
  ::scat::testing::TempDir tmp_;
  std::unique_ptr<DepthServer> server_;
  std::unique_ptr<pb::DepthService::Stub> stub_;
};

TEST_F(WatchTest, ANewFileIsSwappedInAndABadOneIsRefused) {
  const std::string first = Version();
  Replace(tmp_ / "models/serve.ckpt", ReadBytes(tmp_ / "b.ckpt"));
  ASSERT_TRUE(Eventually([&] { return Reloads("ok") == 1; })) << server_->metrics().Text();
  const std::string second = Version();
  EXPECT_NE(second, first);
  pb::EstimateResponse est;
  auto ctx = Ctx();
  ASSERT_TRUE(stub_->Estimate(ctx.get(), RawRequest(128, 64), &est).ok());
  EXPECT_EQ(est.model().version(), second);
  EXPECT_EQ(est.model().model_id(), "serve.ckpt");

  // Half a checkpoint: refused, the model from b.ckpt keeps serving, and it is tried once.
  const std::string bytes = ReadBytes(tmp_ / "b.ckpt");
  Replace(tmp_ / "models/serve.ckpt", bytes.substr(0, bytes.size() / 2));
  ASSERT_TRUE(Eventually([&] { return Reloads("refused") == 1; })) << server_->metrics().Text();
  EXPECT_EQ(Version(), second);
  auto ctx2 = Ctx();
  pb::EstimateResponse est2;
  ASSERT_TRUE(stub_->Estimate(ctx2.get(), RawRequest(128, 64), &est2).ok());
  EXPECT_EQ(est2.model().version(), second);
  EXPECT_EQ(Reloads("ok"), 1);
}

TEST_F(WatchTest, ARewrittenFileIsReloadedEvenWithTheSameWeights) {
  const std::string first = Version();
  const std::string bytes = ReadBytes(tmp_ / "models/serve.ckpt");
  fs::remove(tmp_ / "models/serve.ckpt");  // missing for a moment: nothing is reloaded
  Replace(tmp_ / "models/serve.ckpt", bytes);
  ASSERT_TRUE(Eventually([&] { return Reloads("ok") == 1; }));
  EXPECT_EQ(Version(), first);  // same weights, same version
  EXPECT_EQ(Reloads("refused"), 0);
}

// ModelFileWatch poll by poll, no thread and no sleep: a change is reloaded on the second
// poll that sees it (settled), a file still changing between polls waits, a missing file
// waits, a bad file is tried once and refused, the old model serving.
TEST(ModelFileWatchTest, ReloadsOnTheSecondPollOfAChangeAndTriesABadFileOnce) {
  ::scat::testing::TempDir tmp;
  fs::create_directories(tmp / "models");
  const fs::path served = fs::path(tmp / "models/serve.ckpt");
  WriteTinyCheckpoint(served.string(), 1);
  WriteTinyCheckpoint(tmp / "b.ckpt", 2);
  WriteTinyCheckpoint(tmp / "c.ckpt", 3);
  ModelManagerOptions mo;
  mo.warmup_runs = 1;
  ModelManager models(mo, nullptr, nullptr);
  ASSERT_TRUE(models.Load(served.string()).ok());
  const std::string first = models.Current()->identity.version;
  ModelFileWatch watch(&models);
  EXPECT_FALSE(watch.Poll());  // unchanged
  EXPECT_FALSE(watch.Poll());

  Replace(served, ReadBytes(tmp / "b.ckpt"));
  EXPECT_FALSE(watch.Poll());  // seen once: waits for it to settle
  Replace(served, ReadBytes(tmp / "c.ckpt"));
  EXPECT_FALSE(watch.Poll());  // changed again between polls: waits again
  EXPECT_EQ(models.Current()->identity.version, first);
  EXPECT_TRUE(watch.Poll());  // the same signature twice: reloaded
  const std::string third = models.Current()->identity.version;
  EXPECT_NE(third, first);
  EXPECT_EQ(watch.attempts(), 1);

  fs::remove(served);
  EXPECT_FALSE(watch.Poll());  // missing: waits, keeps serving
  EXPECT_FALSE(watch.Poll());
  const std::string bytes = ReadBytes(tmp / "b.ckpt");
  Replace(served, bytes.substr(0, bytes.size() / 3));  // a truncated file
  EXPECT_FALSE(watch.Poll());
  EXPECT_TRUE(watch.Poll());  // tried: refused
  EXPECT_EQ(models.Current()->identity.version, third);
  EXPECT_FALSE(watch.Poll());  // the same bad file is not tried again
  EXPECT_FALSE(watch.Poll());
  EXPECT_EQ(watch.attempts(), 2);
}

TEST(FileSignature, ChangesWithContentsAndRename) {
  ::scat::testing::TempDir tmp;
  const fs::path p = tmp / "f";
  EXPECT_EQ(SignatureOf(p.string()).mtime_ns, -1);
  std::ofstream(p) << "abc";
  const FileSignature a = SignatureOf(p.string());
  EXPECT_EQ(a.size, 3);
  EXPECT_GE(a.mtime_ns, 0);
  Replace(p, "abd");  // same size, new inode
  const FileSignature b = SignatureOf(p.string());
  EXPECT_EQ(b.size, 3);
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace scat::serve
