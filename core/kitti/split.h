// Monodepth2 split files: one sample per line, `<date>/<drive folder> <frame index> <l|r>`,
// e.g. `2011_09_26/2011_09_26_drive_0022_sync 473 r` (Eigen's test file writes the frame
// with leading zeros; both parse). `l` is image_02, `r` is image_03.
//
// Values, no ownership; thread-safe.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/util/status.h"

namespace scat::kitti {

struct SplitEntry {
  // `<date>/<drive folder>`, relative to the dataset root. Default: empty.
  std::string folder;
  // Frame index (the %010d of the file name). Default: 0.
  int frame = 0;
  // 'l' (image_02) or 'r' (image_03). Default: 'l'.
  char side = 'l';

  bool operator==(const SplitEntry& o) const { return folder == o.folder && frame == o.frame && side == o.side; }
};

// Blank lines are skipped; INVALID_ARGUMENT naming the line for anything malformed.
StatusOr<std::vector<SplitEntry>> ParseSplit(std::string_view text);
// One line per entry, `folder frame side\n`, frame without padding (Monodepth2's train files).
std::string FormatSplit(const std::vector<SplitEntry>& entries);

StatusOr<std::vector<SplitEntry>> ReadSplitFile(const std::string& path);
Status WriteSplitFile(const std::string& path, const std::vector<SplitEntry>& entries);

}  // namespace scat::kitti
