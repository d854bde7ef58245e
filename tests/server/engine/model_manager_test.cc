// The model manager's loads read the checkpoint through the Env (DepthEstimatorOptions.env):
// a file that vanishes between the watcher's stat and the read, or that is replaced or still
// being written while it is read, is refused with its cause and the old model keeps serving.
#include "server/engine/model_manager.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/io/file.h"
#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {
namespace fs = std::filesystem;

// Reads of one path (`watched`) go wrong the way `mode` says; everything else is the real disk.
class ChangingFileEnv : public EnvWrapper {
 public:
  enum class Mode { kNormal, kVanished, kReplacedMidRead, kStillBeingWritten };
  ChangingFileEnv(std::string watched, std::string replacement)
      : EnvWrapper(Env::Default()), watched_(std::move(watched)), replacement_(std::move(replacement)) {}
  Mode mode = Mode::kNormal;

  StatusOr<std::string> ReadFile(const std::string& path) override {
    if (path != watched_ || mode == Mode::kNormal) return target()->ReadFile(path);
    if (mode == Mode::kVanished) return NotFoundError("cannot open " + path + ": No such file or directory");
    ASSIGN_OR_RETURN(std::string bytes, target()->ReadFile(path));
    if (mode == Mode::kStillBeingWritten) return bytes.substr(0, bytes.size() * 2 / 3);
    // The first half read from the old file, the rest from the one renamed over it meanwhile.
    ASSIGN_OR_RETURN(std::string other, target()->ReadFile(replacement_));
    return bytes.substr(0, bytes.size() / 2) + other.substr(std::min(other.size(), bytes.size() / 2));
  }

 private:
  std::string watched_, replacement_;
};

TEST(ModelManagerTest, AFileThatVanishesOrChangesWhileReadIsRefusedAndTheOldModelServes) {
  const fs::path dir = fs::temp_directory_path() / ("scat_manager_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string serving = (dir / "a.ckpt").string(), next = (dir / "b.ckpt").string();
  testing::WriteTinyCheckpoint(serving, 1);
  testing::WriteTinyCheckpoint(next, 2);
  ChangingFileEnv env(next, serving);
  ModelManagerOptions o;
  o.warmup_runs = 1;
  o.estimator.env = &env;
  ModelManager models(o, {}, nullptr);
  auto first = models.Load(serving);
  ASSERT_TRUE(first.ok()) << first.status();
  const std::string version = models.Current()->identity.version;

  struct Case {
    ChangingFileEnv::Mode mode;
    StatusCode code;
    std::string says;
  };
  for (const Case& c : {Case{ChangingFileEnv::Mode::kVanished, StatusCode::kNotFound, "No such file"},
                        Case{ChangingFileEnv::Mode::kReplacedMidRead, StatusCode::kDataLoss, next},
                        Case{ChangingFileEnv::Mode::kStillBeingWritten, StatusCode::kDataLoss, next}}) {
    env.mode = c.mode;
    auto r = models.Load(next);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), c.code) << r.status();
    EXPECT_NE(r.status().message().find("cannot load " + next), std::string::npos) << r.status();
    EXPECT_NE(r.status().message().find(c.says), std::string::npos) << r.status();
    EXPECT_EQ(models.Current()->identity.version, version);  // the old model still serves
    EXPECT_EQ(models.Current()->path, serving);
  }
  env.mode = ChangingFileEnv::Mode::kNormal;  // the file, read whole, loads
  auto good = models.Load(next);
  ASSERT_TRUE(good.ok()) << good.status();
  EXPECT_NE(models.Current()->identity.version, version);
  EXPECT_EQ(models.Current()->path, next);
  fs::remove_all(dir);
}

TEST(ModelManagerTest, AnEstimatorWithoutAnEnvIsRefused) {
  DepthEstimatorOptions o;
  o.env = nullptr;
  auto e = DepthEstimator::Create("any.ckpt", o);
  EXPECT_EQ(e.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(e.status().message(), "DepthEstimatorOptions.env must not be null");
}

}  // namespace
}  // namespace scat::serve
