// Photo textures: TinyCity materials made from crops of real photographs, for domain
// randomisation (issue "Depth that sees the truck next to you"). A network trained on
// procedural textures can recognise a surface by its texture (TinyCity's asphalt, brick,
// paint); with a drive's materials swapped at random for crops of real camera frames it has
// to judge depth from what transfers to real images: perspective, occlusion, where an object
// meets the ground.
//
// Each crop is a random square of a photograph, resized and mirrored into a seamless tile
// (2·crop_px texels a side: the crop, its mirror image to the right, both mirrored below), in
// linear albedo with its mean luminance set to `mean_albedo`. Deterministic for a given file
// list, options and seed.
//
// The photographs must not come from the frames one evaluates on (the shipped scripts use the
// Udacity dashcam video, never KITTI).
#pragma once

#include <string>
#include <vector>

#include "core/synth/texture.h"
#include "core/util/status.h"

namespace scat::synth {

struct PhotoTextureOptions {
  // Crops taken from each photograph. Default: 4.
  int crops_per_image = 4;
  // Side of a crop after resizing, texels (power of two); the tile is twice this. Default: 128.
  int crop_px = 128;
  // Side of a crop before resizing, as a share of the photograph's shorter side, drawn
  // uniformly in [min, max]. Default: 0.2 .. 0.6.
  float min_crop_share = 0.2f, max_crop_share = 0.6f;
  // Metres per texel: the tile covers 2·crop_px·texel_m metres. Default: 0.02 (5.12 m).
  float texel_m = 0.02f;
  // Mean linear luminance of each tile (TinyCity's materials are 0.1-0.4). Default: 0.25.
  float mean_albedo = 0.25f;
  // Most photographs read (the first ones in sorted path order). Default: 64.
  int max_images = 64;
};

// Every .png / .jpg / .jpeg file under `dir` (recursively), sorted. NOT_FOUND when `dir` is
// missing or holds none.
StatusOr<std::vector<std::string>> ListPhotos(const std::string& dir);

// The tiles of `paths` (INVALID_ARGUMENT for bad options, DATA_LOSS for a file that does not
// decode, naming it and the decoder's reason).
StatusOr<std::vector<Texture>> MakePhotoTextures(const std::vector<std::string>& paths,
                                                 const PhotoTextureOptions& options, uint32_t seed);

}  // namespace scat::synth
