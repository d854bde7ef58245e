#include "core/kitti/poses.h"

#include <cstdio>
#include <sstream>

#include "core/io/file.h"

namespace scat::kitti {

StatusOr<std::vector<Mat34>> ParsePoses(std::string_view text) {
  std::vector<Mat34> out;
  std::istringstream in{std::string(text)};
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream ls(line);
    Mat34 m{};
    int n = 0;
    double v;
    while (ls >> v) {
      if (n < 12) m[n] = v;
      ++n;
    }
    if (n != 12 || !ls.eof())
      return InvalidArgumentError("pose line " + std::to_string(lineno) + " must hold 12 numbers");
    out.push_back(m);
  }
  return out;
}

std::string FormatPoses(const std::vector<Mat34>& poses) {
  std::string s;
  char buf[32];
  for (const auto& m : poses) {
    for (int i = 0; i < 12; ++i) {
      std::snprintf(buf, sizeof(buf), "%s%.9e", i ? " " : "", m[i]);
      s += buf;
    }
    s += "\n";
  }
  return s;
}

StatusOr<std::vector<Mat34>> ReadPoses(const std::string& path) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  auto r = ParsePoses(text);
  if (!r.ok()) return r.status().WithContext(path);
  return r;
}

Status WritePoses(const std::string& path, const std::vector<Mat34>& poses) {
  return WriteFileAtomic(path, FormatPoses(poses));
}

Mat34 Compose(const Mat34& a, const Mat34& b) {
  Mat34 o{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      double s = c == 3 ? a[r * 4 + 3] : 0.0;
      for (int k = 0; k < 3; ++k) s += a[r * 4 + k] * b[k * 4 + c];
      o[r * 4 + c] = s;
    }
  return o;
}

Mat34 InverseRigid(const Mat34& m) {
  Mat34 o{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) o[r * 4 + c] = m[c * 4 + r];
    o[r * 4 + 3] = -(m[0 * 4 + r] * m[3] + m[1 * 4 + r] * m[7] + m[2 * 4 + r] * m[11]);
  }
  return o;
}

}  // namespace scat::kitti
