// Procedural material textures for TinyCity, baked once per scene from a seed.
//
// Textures are baked once per process and shared by all scenes, which vary them by tint,
// gain and offset; baking per scene would dominate short sequences. Each bakes a tiling texture with detail at several scales (grain, aggregate, joints,
// per-brick and per-slab tone, stains), because self-supervised depth learns from
// photometric gradients and flat colours teach nothing. Thread-safe: pure functions.
#pragma once

#include <cstdint>

#include "core/synth/texture.h"

namespace scat::synth {

// Asphalt, 10.24 m tile at 2 cm: grain, light/dark aggregate, patch tone.
Texture BakeAsphalt(uint32_t seed, Vec3 base);
// Paving slabs 0.8 x 0.4 m in running bond, 6.4 m tile at 2.5 cm, dark joints.
Texture BakePaving(uint32_t seed, Vec3 base);
// Brick courses 25.6 x 6.4 cm (8 mm mortar), 4.096 m tile at 8 mm; per-brick tone. White-ish
// brick tinted per building at shading time.
Texture BakeBrick(uint32_t seed);
// Plaster with low-frequency stains and fine grain, 5.12 m tile at 2 cm (grey, tinted).
Texture BakePlaster(uint32_t seed);
// Foliage: leaf clusters with dark gaps, 5.12 m tile at 2 cm (grey-green, tinted).
Texture BakeFoliage(uint32_t seed);
// Cloud density (grey) for the sky's cloud deck, 5.12 units square at 0.02.
Texture BakeClouds(uint32_t seed);

// Every material texture, baked from fixed seeds.
struct TextureSet {
  Texture asphalt, paving, brick, plaster, foliage, clouds;
};
// Baked on first use (about 0.2 s), then shared by every scene of the process; thread-safe.
const TextureSet& SharedTextures();

}  // namespace scat::synth
