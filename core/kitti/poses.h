// Camera poses as text, the KITTI odometry convention: one line per frame, 12 floats, the
// row-major 3x4 camera-to-world matrix [R | t] (world = the first frame's camera, so line 0
// is the identity; camera axes x right, y down, z forward; metres).
//
// Values, no ownership; thread-safe.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/kitti/calib.h"
#include "core/util/status.h"

namespace scat::kitti {

// INVALID_ARGUMENT naming the line unless every non-blank line has exactly 12 numbers.
StatusOr<std::vector<Mat34>> ParsePoses(std::string_view text);
// %.9e, space-separated.
std::string FormatPoses(const std::vector<Mat34>& poses);
StatusOr<std::vector<Mat34>> ReadPoses(const std::string& path);
Status WritePoses(const std::string& path, const std::vector<Mat34>& poses);

// a · b for rigid 3x4 transforms (the implicit last row 0 0 0 1).
Mat34 Compose(const Mat34& a, const Mat34& b);
// The inverse of a rigid transform [R | t]: [Rᵀ | −Rᵀt].
Mat34 InverseRigid(const Mat34& m);

}  // namespace scat::kitti
