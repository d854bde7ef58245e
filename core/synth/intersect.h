// Ray-shape intersection for TinyCity: boxes, spheres, cylinders, and the compound objects
// (parked cars, trees, poles, bushes) built from them.
//
// Rays are o + t·d with d not normalised (the renderer uses d = R·K⁻¹[u v 1], so t is the
// camera depth). Each function returns the nearest t in (t_min, t_max) or leaves the hit
// untouched. Thread-safe: pure functions.
#pragma once

#include <algorithm>

#include "core/synth/scene.h"

namespace scat::synth {

struct Hit {
  float t = 1e30f;
  Vec3 n;  // unit normal facing the ray
  Surface surface = Surface::kSky;
  int index = -1;  // object index, or building index (with `side`)
  int side = 0;
};

// Slab test; the entry distance in *t_enter. False when missed or outside (t_min, t_max).
inline bool RayBox(Vec3 o, Vec3 inv_d, const Aabb& b, float t_min, float t_max, float* t_enter, int* axis) {
  float t0 = (b.lo.x - o.x) * inv_d.x, t1 = (b.hi.x - o.x) * inv_d.x;
  if (t0 > t1) std::swap(t0, t1);
  float ty0 = (b.lo.y - o.y) * inv_d.y, ty1 = (b.hi.y - o.y) * inv_d.y;
  if (ty0 > ty1) std::swap(ty0, ty1);
  float tz0 = (b.lo.z - o.z) * inv_d.z, tz1 = (b.hi.z - o.z) * inv_d.z;
  if (tz0 > tz1) std::swap(tz0, tz1);
  int ax = 0;
  float tn = t0;
  if (ty0 > tn) { tn = ty0; ax = 1; }
  if (tz0 > tn) { tn = tz0; ax = 2; }
  const float tf = std::min(t1, std::min(ty1, tz1));
  if (tn > tf || tf <= t_min || tn >= t_max) return false;
  if (tn <= t_min) return false;  // starting inside: only from the renderer's offset origins
  *t_enter = tn;
  *axis = ax;
  return true;
}

// Sphere with radii (r, r·sy, r): an ellipsoid squashed or stretched vertically.
inline bool RayEllipsoid(Vec3 o, Vec3 d, Vec3 c, float r, float sy, float t_min, float t_max, float* t, Vec3* n) {
  Vec3 oc = o - c;
  const float isy = 1.0f / sy;
  oc.y *= isy;
  Vec3 dd = V(d.x, d.y * isy, d.z);
  const float a = Dot(dd, dd), b = Dot(oc, dd), cc = Dot(oc, oc) - r * r;
  const float disc = b * b - a * cc;
  if (disc < 0) return false;
  const float tt = (-b - std::sqrt(disc)) / a;
  if (tt <= t_min || tt >= t_max) return false;
  *t = tt;
  Vec3 p = oc + dd * tt;  // on the unit-scaled sphere
  *n = Normalize(V(p.x, p.y * isy, p.z));
  return true;
}

// Vertical (y) cylinder of radius r around (cx, cz), y in [y0, y1]; side surface only.
inline bool RayCylinderY(Vec3 o, Vec3 d, float cx, float cz, float r, float y0, float y1, float t_min, float t_max,
                         float* t, Vec3* n) {
  const float ox = o.x - cx, oz = o.z - cz;
  const float a = d.x * d.x + d.z * d.z, b = ox * d.x + oz * d.z, c = ox * ox + oz * oz - r * r;
  const float disc = b * b - a * c;
  if (disc < 0 || a < 1e-12f) return false;
  const float tt = (-b - std::sqrt(disc)) / a;
  if (tt <= t_min || tt >= t_max) return false;
  const float y = o.y + tt * d.y;
  if (y < y0 || y > y1) return false;
  *t = tt;
  *n = V((ox + tt * d.x) / r, 0, (oz + tt * d.z) / r);
  return true;
}

// Cylinder along x of radius r around (cy, cz), x in [x0, x1]; side and flat caps.
inline bool RayCylinderX(Vec3 o, Vec3 d, float cy, float cz, float r, float x0, float x1, float t_min, float t_max,
                         float* t, Vec3* n) {
  const float oy = o.y - cy, oz = o.z - cz;
  const float a = d.y * d.y + d.z * d.z, b = oy * d.y + oz * d.z, c = oy * oy + oz * oz - r * r;
  bool hit = false;
  const float disc = b * b - a * c;
  if (disc >= 0 && a > 1e-12f) {
    const float tt = (-b - std::sqrt(disc)) / a;
    const float x = o.x + tt * d.x;
    if (tt > t_min && tt < t_max && x >= x0 && x <= x1) {
      *t = tt;
      *n = V(0, (oy + tt * d.y) / r, (oz + tt * d.z) / r);
      hit = true;
      t_max = tt;
    }
  }
  if (std::fabs(d.x) > 1e-9f) {
    const float xc = o.x < x0 ? x0 : x1;
    const float tt = (xc - o.x) / d.x;
    const float py = oy + tt * d.y, pz = oz + tt * d.z;
    if (tt > t_min && tt < t_max && py * py + pz * pz <= r * r && (o.x < x0 || o.x > x1)) {
      *t = tt;
      *n = V(o.x < x0 ? -1.f : 1.f, 0, 0);
      hit = true;
    }
  }
  return hit;
}

// Entry and exit distances of the ray's line through the box (slab test; tn > tf: missed).
inline void BoxSpan(Vec3 o, Vec3 inv_d, const Aabb& b, float* tn, float* tf) {
  float t0 = (b.lo.x - o.x) * inv_d.x, t1 = (b.hi.x - o.x) * inv_d.x;
  float n = std::min(t0, t1), f = std::max(t0, t1);
  t0 = (b.lo.y - o.y) * inv_d.y, t1 = (b.hi.y - o.y) * inv_d.y;
  n = std::max(n, std::min(t0, t1)), f = std::min(f, std::max(t0, t1));
  t0 = (b.lo.z - o.z) * inv_d.z, t1 = (b.hi.z - o.z) * inv_d.z;
  *tn = std::max(n, std::min(t0, t1));
  *tf = std::min(f, std::max(t0, t1));
}

// Whether an object with bounds `b` can have a hit in (t_min, t_max): the segment meets the
// box, entering it after t_min or starting inside it (shadow rays leaving a surface).
inline bool ObjectBoundsAdmit(const Aabb& b, Vec3 o, Vec3 inv_d, float t_min, float t_max) {
  float tn, tf;
  BoxSpan(o, inv_d, b, &tn, &tf);
  if (!(tn <= tf && tf > t_min && tn < t_max)) return false;
  return tn > t_min || (o.x > b.lo.x && o.x < b.hi.x && o.y > b.lo.y && o.y < b.hi.y && o.z > b.lo.z && o.z < b.hi.z);
}

// Nearest hit of object `i` with t in (t_min, hit->t); updates *hit. inv_d = 1 / d.
bool IntersectObject(const Scene& s, int i, Vec3 o, Vec3 d, Vec3 inv_d, float t_min, Hit* hit);
// The same without the bounds test. REQUIRES: ObjectBoundsAdmit(box, o, inv_d, t_min, hit->t).
bool IntersectObjectParts(const Scene& s, int i, Vec3 o, Vec3 d, Vec3 inv_d, float t_min, Hit* hit);
// Whether object `i` has any hit with t > t_min (shadow rays: no nearest hit, no normal).
// REQUIRES: ObjectBoundsAdmit(box, o, inv_d, t_min, 1e30f).
bool ObjectPartsBlock(const Scene& s, int i, Vec3 o, Vec3 d, Vec3 inv_d, float t_min);

}  // namespace scat::synth
