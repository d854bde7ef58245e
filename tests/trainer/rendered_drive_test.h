// A GoogleTest fixture with one TinyCity render made by scat-synth once per test suite, in a
// temporary folder removed after the suite. CRTP: the suite names its scat-synth arguments
// (after --output) with a static SynthArgs().
//
//   class StereoFrameTest : public RenderedDriveTest<StereoFrameTest> {
//    public:
//     static std::string SynthArgs() { return "--sequences 1 --frames 4 --width 160 ..."; }
//   };
#pragma once

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <string>

#include "tests/test_util.h"

namespace scat::train {

template <typename Suite>
class RenderedDriveTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    torch::set_num_threads(1);
    dir_ = new testing::TempDir();
    auto r = testing::Exec(testing::BinDir() + "/scat-synth --output " + Root() + " " + Suite::SynthArgs());
    ASSERT_EQ(r.code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  // The render's dataset root.
  static std::string Root() { return *dir_ / "data"; }

 private:
  inline static testing::TempDir* dir_ = nullptr;
};

}  // namespace scat::train
