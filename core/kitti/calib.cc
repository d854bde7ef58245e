#include "core/kitti/calib.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "core/io/file.h"

namespace scat::kitti {
namespace {

std::string Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

// Whitespace-separated floats; false when any token is not a number.
bool ParseFloats(const std::string& text, std::vector<double>* out) {
  out->clear();
  const char* p = text.c_str();
  while (*p) {
    while (*p && std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (!*p) break;
    char* end = nullptr;
    double v = std::strtod(p, &end);
    if (end == p) return false;
    out->push_back(v);
    p = end;
  }
  return true;
}

std::string FormatFloats(const double* v, size_t n) {
  std::string s;
  char buf[32];
  for (size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof(buf), "%s%e", i ? " " : "", v[i]);
    s += buf;
  }
  return s;
}

template <size_t N>
StatusOr<std::array<double, N>> FixedFloats(const CalibEntries& e, const std::string& key) {
  ASSIGN_OR_RETURN(std::vector<double> v, CalibFloats(e, key, N));
  std::array<double, N> a{};
  std::copy(v.begin(), v.end(), a.begin());
  return a;
}

std::string TimeOr(const std::string& t) { return t.empty() ? "01-Jan-2000 00:00:00" : t; }

}  // namespace

StatusOr<CalibEntries> ParseCalibEntries(std::string_view text) {
  CalibEntries out;
  std::istringstream in{std::string(text)};
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::string t = Trim(line);
    if (t.empty()) continue;
    size_t colon = t.find(':');
    if (colon == std::string::npos || colon == 0)
      return InvalidArgumentError("calibration line " + std::to_string(lineno) + " is not `key: value`: " + t);
    out[Trim(std::string_view(t).substr(0, colon))] = Trim(std::string_view(t).substr(colon + 1));
  }
  return out;
}

StatusOr<std::vector<double>> CalibFloats(const CalibEntries& entries, const std::string& key, size_t count) {
  auto it = entries.find(key);
  if (it == entries.end()) return NotFoundError("calibration key missing: " + key);
  std::vector<double> v;
  if (!ParseFloats(it->second, &v)) return InvalidArgumentError("calibration key " + key + " is not numeric");
  if (v.size() != count)
    return InvalidArgumentError("calibration key " + key + " has " + std::to_string(v.size()) + " values, expected " +
                                std::to_string(count));
  return v;
}

StatusOr<CamToCamCalibration> ParseCamToCam(std::string_view text) {
  ASSIGN_OR_RETURN(CalibEntries e, ParseCalibEntries(text));
  CamToCamCalibration c;
  if (auto it = e.find("calib_time"); it != e.end()) c.calib_time = it->second;
  for (int i = 0; i < 4; ++i) {
    const std::string sfx = "_0" + std::to_string(i);
    if (!e.count("P_rect" + sfx) || !e.count("S_rect" + sfx)) continue;
    RectifiedCamera cam;
    ASSIGN_OR_RETURN(cam.P_rect, FixedFloats<12>(e, "P_rect" + sfx));
    ASSIGN_OR_RETURN(auto size, FixedFloats<2>(e, "S_rect" + sfx));
    cam.width = static_cast<int>(std::lround(size[0]));
    cam.height = static_cast<int>(std::lround(size[1]));
    if (e.count("R_rect" + sfx)) {
      ASSIGN_OR_RETURN(cam.R_rect, FixedFloats<9>(e, "R_rect" + sfx));
    }
    c.cameras[i] = cam;
  }
  if (c.cameras.empty()) return InvalidArgumentError("calib_cam_to_cam has no camera with P_rect_0i and S_rect_0i");
  return c;
}

StatusOr<CamToCamCalibration> ReadCamToCam(const std::string& path) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  auto c = ParseCamToCam(text);
  if (!c.ok()) return c.status().WithContext(path);
  return c;
}

std::string FormatCamToCam(const CamToCamCalibration& calib) {
  std::string s = "calib_time: " + TimeOr(calib.calib_time) + "\ncorner_dist: 9.950000e-02\n";
  for (const auto& [i, cam] : calib.cameras) {
    const std::string sfx = "_0" + std::to_string(i);
    const double size[2] = {static_cast<double>(cam.width), static_cast<double>(cam.height)};
    const double K[9] = {cam.P_rect[0], cam.P_rect[1], cam.P_rect[2], cam.P_rect[4], cam.P_rect[5],
                         cam.P_rect[6], cam.P_rect[8], cam.P_rect[9], cam.P_rect[10]};
    const double D[5] = {0, 0, 0, 0, 0};
    const double fx = cam.P_rect[0] != 0 ? cam.P_rect[0] : 1.0;
    const double T[3] = {cam.P_rect[3] / fx, cam.P_rect[7] / fx, cam.P_rect[11]};
    s += "S" + sfx + ": " + FormatFloats(size, 2) + "\n";
    s += "K" + sfx + ": " + FormatFloats(K, 9) + "\n";
    s += "D" + sfx + ": " + FormatFloats(D, 5) + "\n";
    s += "R" + sfx + ": " + FormatFloats(kIdentity3.data(), 9) + "\n";
    s += "T" + sfx + ": " + FormatFloats(T, 3) + "\n";
    s += "S_rect" + sfx + ": " + FormatFloats(size, 2) + "\n";
    s += "R_rect" + sfx + ": " + FormatFloats(cam.R_rect.data(), 9) + "\n";
    s += "P_rect" + sfx + ": " + FormatFloats(cam.P_rect.data(), 12) + "\n";
  }
  return s;
}

Status WriteCamToCam(const std::string& path, const CamToCamCalibration& calib) {
  return WriteFileAtomic(path, FormatCamToCam(calib));
}

StatusOr<VeloToCamCalibration> ParseVeloToCam(std::string_view text) {
  ASSIGN_OR_RETURN(CalibEntries e, ParseCalibEntries(text));
  VeloToCamCalibration v;
  if (auto it = e.find("calib_time"); it != e.end()) v.calib_time = it->second;
  ASSIGN_OR_RETURN(v.R, FixedFloats<9>(e, "R"));
  ASSIGN_OR_RETURN(v.T, FixedFloats<3>(e, "T"));
  return v;
}

StatusOr<VeloToCamCalibration> ReadVeloToCam(const std::string& path) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  auto v = ParseVeloToCam(text);
  if (!v.ok()) return v.status().WithContext(path);
  return v;
}

std::string FormatVeloToCam(const VeloToCamCalibration& calib) {
  const double zero2[2] = {0, 0};
  return "calib_time: " + TimeOr(calib.calib_time) + "\nR: " + FormatFloats(calib.R.data(), 9) +
         "\nT: " + FormatFloats(calib.T.data(), 3) + "\ndelta_f: " + FormatFloats(zero2, 2) +
         "\ndelta_c: " + FormatFloats(zero2, 2) + "\n";
}

Status WriteVeloToCam(const std::string& path, const VeloToCamCalibration& calib) {
  return WriteFileAtomic(path, FormatVeloToCam(calib));
}

StatusOr<NormalizedIntrinsics> NormalizedIntrinsicsOf(const RectifiedCamera& cam) {
  if (cam.width <= 0 || cam.height <= 0) return InvalidArgumentError("camera has no image size (S_rect)");
  NormalizedIntrinsics n;
  n.fx = cam.P_rect[0] / cam.width;
  n.cx = cam.P_rect[2] / cam.width;
  n.fy = cam.P_rect[5] / cam.height;
  n.cy = cam.P_rect[6] / cam.height;
  return n;
}

RectifiedCamera PinholeCamera(double fx, double fy, double cx, double cy, int width, int height, double baseline_m) {
  RectifiedCamera c;
  c.P_rect = {fx, 0, cx, -fx * baseline_m, 0, fy, cy, 0, 0, 0, 1, 0};
  c.width = width;
  c.height = height;
  return c;
}

StatusOr<Mat34> VeloToImage(const CamToCamCalibration& cam, const VeloToCamCalibration& velo, int camera) {
  auto c0 = cam.cameras.find(0), cc = cam.cameras.find(camera);
  if (c0 == cam.cameras.end()) return NotFoundError("calib_cam_to_cam has no camera 0 (R_rect_00)");
  if (cc == cam.cameras.end()) return NotFoundError("calib_cam_to_cam has no camera " + std::to_string(camera));
  // A = R_rect_00 · [R | T] (3x4), then P · [A; 0 0 0 1].
  double A[12];
  const Mat3& Rr = c0->second.R_rect;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += Rr[r * 3 + k] * (c < 3 ? velo.R[k * 3 + c] : velo.T[k]);
      A[r * 4 + c] = s;
    }
  const Mat34& P = cc->second.P_rect;
  Mat34 out{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      double s = c == 3 ? P[r * 4 + 3] : 0.0;
      for (int k = 0; k < 3; ++k) s += P[r * 4 + k] * A[k * 4 + c];
      out[r * 4 + c] = s;
    }
  return out;
}

}  // namespace scat::kitti
