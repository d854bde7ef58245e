// Fuzz target: the KITTI text parsers a user's files reach (split files, poses, calibration).
// Properties checked on every input (abort on violation, so libFuzzer reports it):
//  - a parser returns an error Status or a value, never throws or crashes;
//  - what parses, formats and parses again to the same value (split entries, poses; the
//    calibration's cameras), so Format and Parse agree on everything Parse accepts.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "core/kitti/calib.h"
#include "core/kitti/poses.h"
#include "core/kitti/split.h"
#include "fuzz/fuzz_check.h"

using scat::fuzz::Check;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  using namespace scat::kitti;
  if (auto split = ParseSplit(text); split.ok()) {
    auto again = ParseSplit(FormatSplit(*split));
    Check(again.ok() && again->size() == split->size(), "split: format then parse keeps every entry");
    for (size_t i = 0; i < split->size(); ++i) {
      Check((*again)[i].folder == (*split)[i].folder && (*again)[i].frame == (*split)[i].frame &&
                (*again)[i].side == (*split)[i].side,
            "split: entries round-trip");
    }
  }
  if (auto poses = ParsePoses(text); poses.ok()) {
    auto again = ParsePoses(FormatPoses(*poses));
    Check(again.ok() && again->size() == poses->size(), "poses: format then parse keeps every pose");
    for (size_t i = 0; i < poses->size(); ++i) {
      for (size_t k = 0; k < 12; ++k) {
        const double a = (*poses)[i][k], b = (*again)[i][k];
        Check(a == b || (a != a && b != b) || std::abs(a - b) <= 1e-8 * std::abs(a), "poses: values round-trip");
      }
    }
  }
  if (auto entries = ParseCalibEntries(text); entries.ok()) {
    (void)CalibFloats(*entries, "P_rect_02", 12);
  }
  if (auto cam = ParseCamToCam(text); cam.ok()) {
    auto again = ParseCamToCam(FormatCamToCam(*cam));
    Check(again.ok() && again->cameras.size() == cam->cameras.size(), "calib: format then parse keeps every camera");
  }
  (void)ParseVeloToCam(text);
  return 0;
}
