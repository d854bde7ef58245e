#include "core/synth/intersect.h"

namespace scat::synth {
namespace {
Vec3 BoxNormal(int axis, Vec3 d) {
  if (axis == 0) return V(d.x > 0 ? -1.f : 1.f, 0, 0);
  if (axis == 1) return V(0, d.y > 0 ? -1.f : 1.f, 0);
  return V(0, 0, d.z > 0 ? -1.f : 1.f);
}

Aabb Box(float x0, float x1, float y0, float y1, float z0, float z1) {
  return {V(std::min(x0, x1), std::min(y0, y1), std::min(z0, z1)), V(std::max(x0, x1), std::max(y0, y1), std::max(z0, z1))};
}

// The object's parts. kAny: any hit in (t_min, ∞) is enough (shadow rays), *hit is unused.
template <bool kAny>
bool Parts(const Scene& s, int i, Vec3 o, Vec3 d, Vec3 inv_d, float t_min, Hit* hit) {
  const Object& ob = s.objects[i];
  float t_max = kAny ? 1e30f : hit->t;
  bool found = false;
  float t;
  Vec3 n;
  int ax;
  // Records a hit of `surf`; true when the search can stop.
  auto take = [&](Surface surf) {
    found = true;
    if (kAny) return true;
    t_max = hit->t = t;
    hit->n = n;
    hit->surface = surf;
    hit->index = i;
    return false;
  };
  switch (ob.kind) {
    case ObjectKind::kCar: {
      const float cx = ob.center.x, cz = ob.center.z, hw = ob.width * 0.5f, hl = ob.length * 0.5f;
      const Aabb body = {V(cx - hw, 0.3f, cz - hl), V(cx + hw, ob.height, cz + hl)};
      const bool van = ob.box.hi.y > 1.7f;
      const float c0 = van ? cz - hl + 0.1f : cz - hl * 0.5f, c1 = van ? cz + hl * 0.45f : cz + hl * 0.35f;
      const Aabb cabin = {V(cx - hw * 0.88f, ob.height - 0.01f, c0), V(cx + hw * 0.88f, ob.box.hi.y, c1)};
      if (RayBox(o, inv_d, body, t_min, t_max, &t, &ax)) {
        n = BoxNormal(ax, d);
        if (take(Surface::kCarBody)) return true;
      }
      if (RayBox(o, inv_d, cabin, t_min, t_max, &t, &ax)) {
        n = BoxNormal(ax, d);
        if (take(Surface::kCarGlass)) return true;
      }
      for (float wz : {cz - hl * 0.68f, cz + hl * 0.68f})
        if (RayCylinderX(o, d, 0.32f, wz, 0.32f, cx - hw + 0.04f, cx + hw - 0.04f, t_min, t_max, &t, &n) &&
            take(Surface::kWheel))
          return true;
      break;
    }
    case ObjectKind::kTree:
      if (RayEllipsoid(o, d, V(ob.center.x, ob.width, ob.center.z), ob.length, 0.85f, t_min, t_max, &t, &n) &&
          take(Surface::kFoliage))
        return true;
      if (RayCylinderY(o, d, ob.center.x, ob.center.z, ob.height, 0, ob.width, t_min, t_max, &t, &n) &&
          take(Surface::kTrunk))
        return true;
      break;
    case ObjectKind::kPole:
      if (RayCylinderY(o, d, ob.center.x, ob.center.z, ob.width, 0, ob.length, t_min, t_max, &t, &n) &&
          take(Surface::kPole))
        return true;
      break;
    case ObjectKind::kTruck:
    case ObjectKind::kBus: {
      const float cx = ob.center.x, cz = ob.center.z, hw = ob.width * 0.5f, hl = ob.length * 0.5f;
      const float h = ob.heading, front = cz + h * hl;
      const bool truck = ob.kind == ObjectKind::kTruck;
      Aabb parts[3];
      Surface surf[3];
      int np = 0;
      if (truck) {
        parts[np] = Box(cx - hw, cx + hw, 0.55f, ob.height, front - h * 2.3f, front), surf[np++] = Surface::kCarBody;
        parts[np] = Box(cx - hw, cx + hw, 1.0f, ob.box.hi.y, cz - h * hl, front - h * 2.45f), surf[np++] = Surface::kCargo;
        parts[np] = Box(cx - hw + 0.3f, cx + hw - 0.3f, 0.45f, 1.0f, cz - h * (hl - 0.3f), front - h * 2.3f),
        surf[np++] = Surface::kCarBody;
      } else {
        parts[np] = Box(cx - hw, cx + hw, 0.3f, ob.height, cz - hl, cz + hl), surf[np++] = Surface::kCarBody;
      }
      for (int k = 0; k < np; ++k)
        if (RayBox(o, inv_d, parts[k], t_min, t_max, &t, &ax)) {
          n = BoxNormal(ax, d);
          if (take(surf[k])) return true;
        }
      const float axles[3] = {front - h * (truck ? 1.4f : 2.6f), cz - h * (hl - (truck ? 1.3f : 3.0f)),
                              cz - h * (hl - 2.6f)};
      for (int k = 0; k < (truck ? 3 : 2); ++k)
        if (RayCylinderX(o, d, 0.5f, axles[k], 0.5f, cx - hw + 0.05f, cx + hw - 0.05f, t_min, t_max, &t, &n) &&
            take(Surface::kWheel))
          return true;
      break;
    }
    case ObjectKind::kBridge:
    case ObjectKind::kPillar:
    case ObjectKind::kHedge:
    case ObjectKind::kFence:
      if (RayBox(o, inv_d, ob.box, t_min, t_max, &t, &ax)) {
        n = BoxNormal(ax, d);
        const Surface k = ob.kind == ObjectKind::kHedge  ? Surface::kFoliage
                          : ob.kind == ObjectKind::kFence ? Surface::kPole
                                                          : Surface::kConcrete;
        if (take(k)) return true;
      }
      break;
    case ObjectKind::kBush:
      if (RayEllipsoid(o, d, V(ob.center.x, ob.width, ob.center.z), ob.length, 0.8f, t_min, t_max, &t, &n) &&
          take(Surface::kFoliage))
        return true;
      break;
  }
  return found;
}

}  // namespace

bool IntersectObject(const Scene& s, int i, Vec3 o, Vec3 d, Vec3 inv_d, float t_min, Hit* hit) {
  if (!ObjectBoundsAdmit(s.objects[i].box, o, inv_d, t_min, hit->t)) return false;
  return Parts<false>(s, i, o, d, inv_d, t_min, hit);
}

bool IntersectObjectParts(const Scene& s, int i, Vec3 o, Vec3 d, Vec3 inv_d, float t_min, Hit* hit) {
  return Parts<false>(s, i, o, d, inv_d, t_min, hit);
}

bool ObjectPartsBlock(const Scene& s, int i, Vec3 o, Vec3 d, Vec3 inv_d, float t_min) {
  return Parts<true>(s, i, o, d, inv_d, t_min, nullptr);
}

}  // namespace scat::synth
