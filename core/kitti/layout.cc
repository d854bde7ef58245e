#include "core/kitti/layout.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace scat::kitti {
namespace {
std::string Frame10(int frame) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%010d", frame);
  return buf;
}
std::string Cam(char side) { return "image_0" + std::to_string(CameraOfSide(side)); }
}  // namespace

std::string DriveFolderName(const std::string& date, int drive) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%04d", drive);
  return date + "_drive_" + buf + "_sync";
}

std::string DriveFolder(const std::string& date, int drive) { return date + "/" + DriveFolderName(date, drive); }

std::string DateOfFolder(const std::string& folder) { return folder.substr(0, folder.find('/')); }

int CameraOfSide(char side) { return side == 'r' ? 3 : 2; }

std::string ImagePath(const std::string& root, const std::string& folder, int frame, char side) {
  return root + "/" + folder + "/" + Cam(side) + "/data/" + Frame10(frame) + ".png";
}

std::string DepthGtPath(const std::string& root, const std::string& folder, int frame, char side) {
  return root + "/" + folder + "/proj_depth/groundtruth/" + Cam(side) + "/" + Frame10(frame) + ".png";
}

std::string VelodynePath(const std::string& root, const std::string& folder, int frame) {
  return root + "/" + folder + "/velodyne_points/data/" + Frame10(frame) + ".bin";
}

std::string PosesPath(const std::string& root, const std::string& folder) { return root + "/" + folder + "/poses.txt"; }

std::string CamToCamPath(const std::string& root, const std::string& date) {
  return root + "/" + date + "/calib_cam_to_cam.txt";
}

std::string VeloToCamPath(const std::string& root, const std::string& date) {
  return root + "/" + date + "/calib_velo_to_cam.txt";
}

StatusOr<std::vector<int>> ListFrames(const std::string& root, const std::string& folder, char side) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(root) / folder / Cam(side) / "data";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return NotFoundError("no image folder: " + dir.string());
  std::vector<int> frames;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string stem = e.path().stem().string();
    if (e.path().extension() != ".png" || stem.size() != 10) continue;
    char* end = nullptr;
    long f = std::strtol(stem.c_str(), &end, 10);
    if (*end == '\0') frames.push_back(static_cast<int>(f));
  }
  if (ec) return InternalError("cannot list " + dir.string() + ": " + ec.message());
  std::sort(frames.begin(), frames.end());
  return frames;
}

}  // namespace scat::kitti
