// Paths of the KITTI raw layout (REFERENCE §3), plus where TinyCity puts depth and poses:
//
//   <root>/<date>/calib_cam_to_cam.txt, calib_velo_to_cam.txt
//   <root>/<date>/<date>_drive_<nnnn>_sync/image_0{2,3}/data/%010d.png
//   <root>/<date>/<date>_drive_<nnnn>_sync/velodyne_points/data/%010d.bin
//   <root>/<date>/<date>_drive_<nnnn>_sync/proj_depth/groundtruth/image_0{2,3}/%010d.png
//       (the data_depth_annotated convention, here inside the drive folder)
//   <root>/<date>/<date>_drive_<nnnn>_sync/poses.txt  (TinyCity: 3x4 camera-to-world per frame)
//
// `folder` arguments are `<date>/<drive folder>` as in split files. Pure string functions
// except ListFrames; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/util/status.h"

namespace scat::kitti {

// "<date>_drive_%04d_sync".
std::string DriveFolderName(const std::string& date, int drive);
// "<date>/<date>_drive_%04d_sync".
std::string DriveFolder(const std::string& date, int drive);
// The date part of "<date>/<drive folder>" (everything before the first '/').
std::string DateOfFolder(const std::string& folder);
// 2 for 'l', 3 for 'r'.
int CameraOfSide(char side);

std::string ImagePath(const std::string& root, const std::string& folder, int frame, char side = 'l');
std::string DepthGtPath(const std::string& root, const std::string& folder, int frame, char side = 'l');
std::string VelodynePath(const std::string& root, const std::string& folder, int frame);
std::string PosesPath(const std::string& root, const std::string& folder);
std::string CamToCamPath(const std::string& root, const std::string& date);
std::string VeloToCamPath(const std::string& root, const std::string& date);

// Sorted frame indices of <folder>/image_0x/data/*.png. NOT_FOUND when the folder is missing.
StatusOr<std::vector<int>> ListFrames(const std::string& root, const std::string& folder, char side = 'l');

}  // namespace scat::kitti
