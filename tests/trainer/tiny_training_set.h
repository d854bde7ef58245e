// The smallest TinyCity training set the trainer's process tests run on: two drives of 8
// frames at 64x64 (scat-synth, seed 3, stereo included) in <dir>/data, and <dir>/train.txt
// naming frames 1..6 of both drives: 12 samples with both temporal neighbours.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "core/io/file.h"
#include "tests/test_util.h"

namespace scat::testing {

inline void WriteTinyTrainingSet(const std::string& dir) {
  auto r = Exec(BinDir() + "/scat-synth --output " + dir + "/data" +
                               " --sequences 2 --frames 8 --width 64 --height 64 --seed 3 --test-fraction 0 --val-fraction 0");
  ASSERT_EQ(r.code, 0) << r.output;
  std::string split;
  for (int d = 1; d <= 2; ++d)
    for (int f = 1; f <= 6; ++f) split += "2000_01_01/2000_01_01_drive_000" + std::to_string(d) + "_sync " + std::to_string(f) + " l\n";
  ASSERT_TRUE(WriteFileAtomic(dir + "/train.txt", split).ok());
}

// A suite over one such set, made once per suite in a temporary folder (dir_) and removed after.
class TinyTrainingSetTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    WriteTinyTrainingSet(dir_->path());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  inline static TempDir* dir_ = nullptr;
};

}  // namespace scat::testing
