// What a training run tells its user: a progress line (step, epoch, loss, images/s, the share
// of time spent waiting for data, ETA), the JSONL log of every logged step, and the loss plot.
//
// The progress line redraws in place on a terminal and prints one line per logged step
// otherwise (CI logs, `| tee`). log.jsonl gets one JSON object per logged step and per
// validation; on resume it is cut back to the checkpoint's step so the file reads as one run.
//
// Thread-safety: one training thread.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "core/util/status.h"

namespace scat::train {

struct StepRecord {
  int64_t step = 0;  // global step, 1-based (the step just taken)
  int64_t epoch = 0;
  double loss = 0;
  double lr = 0;
  double images_per_s = 0;
  double data_wait_share = 0;  // of the wall time since the previous record
  double forward_s = 0, backward_s = 0, optimizer_s = 0, data_s = 0;  // means per step
  nlohmann::json extra = nlohmann::json::object();
  nlohmann::json ToJson() const;
};

// "1h02m", "3m05s", "12s".
std::string FormatDuration(double seconds);

// "[####......] step 120/2000 ep 1 loss 0.1234 3.1 img/s data 4% ETA 10m05s"
std::string ProgressLine(const StepRecord& r, int64_t total_steps, double eta_seconds);

class JsonlLog {
 public:
  // Opens `path` for appending; when `keep_up_to_step` ≥ 0, first rewrites it (atomically)
  // keeping only records with step ≤ keep_up_to_step (a resume). INTERNAL on I/O errors.
  static StatusOr<JsonlLog> Open(const std::string& path, int64_t keep_up_to_step = -1);
  JsonlLog(JsonlLog&& o) noexcept;
  JsonlLog& operator=(JsonlLog&& o) noexcept;
  ~JsonlLog();

  // One line, flushed.
  Status Append(const nlohmann::json& record);

 private:
  explicit JsonlLog(std::FILE* f) : f_(f) {}
  std::FILE* f_ = nullptr;
};

// Every record of a log.jsonl (lines that do not parse are skipped).
StatusOr<std::vector<nlohmann::json>> ReadJsonl(const std::string& path);

// The loss curve of the step records (and validation points with `val_<metric>`), drawn with
// OpenCV and written atomically as PNG. INVALID_ARGUMENT when there is no step record.
Status WriteLossPlot(const std::string& png_path, const std::vector<nlohmann::json>& records,
                     const std::string& title = "training loss");

}  // namespace scat::train
