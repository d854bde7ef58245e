// Materials and light for TinyCity: what a ray hit looks like, and the sky it did not hit.
//
// ShadeHit() evaluates the procedural material of a surface (asphalt with lane markings,
// paving and kerb stone, brick or plaster façades with windows and doors, car paint with
// highlights, glass, tyres, bark, foliage, metal) and lights it: Lambertian sun times the
// visibility the renderer traced, hemispherical sky ambient, a ground bounce, Blinn-Phong
// highlights and Fresnel sky reflections on paint and glass. Results are linear radiance;
// ToneMap() turns them into 8-bit sRGB-like values.
//
// Thread-safe: pure functions of an immutable Scene.
#pragma once

#include <cstdint>

#include "core/synth/intersect.h"
#include "core/synth/scene.h"

namespace scat::synth {

// p: hit point; dn: unit view direction; footprint: pixel size on the surface in metres;
// sun_vis: 1 lit, 0 in shadow.
Vec3 ShadeHit(const Scene& s, const Hit& h, Vec3 p, Vec3 dn, float footprint, float sun_vis);

// Sky radiance towards unit direction dn (gradient, sun glow, a cloud layer).
Vec3 SkyColor(const Scene& s, Vec3 dn, bool clouds = true);

// Aerial perspective: blend towards the haze colour with distance (metres).
Vec3 ApplyHaze(const Scene& s, Vec3 c, float distance);

// Linear radiance × exposure -> 8-bit, through a soft shoulder and a 1/2.2 gamma.
void ToneMap(const Scene& s, Vec3 c, uint8_t* bgr);

}  // namespace scat::synth
