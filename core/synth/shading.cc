#include "core/synth/shading.h"

#include <array>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace scat::synth {
namespace {

// 0..1 coverage of a band |x - c| < half_w, antialiased over the footprint.
float Band(float x, float c, float half_w, float fp) {
  const float e = std::max(fp, 0.004f) * 0.5f;
  return 1.0f - SmoothStep(half_w - e, half_w + e, std::fabs(x - c));
}

float Pow2n(float x, int squarings) {
  for (int i = 0; i < squarings; ++i) x *= x;
  return x;
}

struct Mat {
  Vec3 albedo;
  Vec3 emission;          // unlit radiance added (glass interiors, reflections)
  float spec = 0;         // Blinn-Phong strength
  int shine = 6;          // exponent 2^shine
  float reflect = 0;      // Fresnel sky reflection at normal incidence
};

Vec3 Road(const Scene& s, Vec3 p, float fp) {
  Vec3 a = s.asphalt->Sample(p.x, p.z + s.tex_offset, fp) * s.asphalt_gain;
  const uint32_t ns = s.noise_seed;
  // Wheel tracks polished dark, around each lane's centre.
  const float ax = std::fabs(p.x);
  const int lanes = s.lanes[p.x > 0 ? 1 : 0];
  const float track = ax < lanes * s.lane_w ? std::fabs(ax - (Floor(ax / s.lane_w) + 0.5f) * s.lane_w)
                                            : ax - (lanes - 0.5f) * s.lane_w;
  a = a * (1.0f - 0.1f * (1.0f - SmoothStep(0.5f, 1.1f, track)));
  const float gutter = std::min(std::fabs(p.x - s.edge_x[0]), std::fabs(p.x - s.edge_x[1]));
  a = a * (0.8f + 0.2f * SmoothStep(0.05f, 0.35f, gutter));
  float paint = 0;
  const float cycle = s.dash_len + s.dash_gap;
  const float zc = p.z - Floor(p.z / cycle) * cycle;
  const float e = std::max(fp, 0.004f);
  const float dash = SmoothStep(-e, e, zc) * (1.0f - SmoothStep(s.dash_len - e, s.dash_len + e, zc));
  paint = std::max(paint, Band(p.x, 0, 0.06f, fp) * dash);
  for (int side = 0; side < 2; ++side) {
    const float sign = side ? 1.0f : -1.0f;
    for (int j = 1; j < s.lanes[side]; ++j) paint = std::max(paint, Band(p.x, sign * j * s.lane_w, 0.06f, fp) * dash);
    if (s.park_w[side] > 1.0f) paint = std::max(paint, Band(p.x, sign * s.lanes[side] * s.lane_w, 0.07f, fp));
  }
  if (paint > 0) {
    const float wear = 0.55f + 0.45f * ValueNoise(p.x * 12, p.z * 3, ns + 2);
    a = Mix(a, V(0.78f, 0.78f, 0.74f) * wear, paint);
  }
  return a;
}

Vec3 Pavement(const Scene& s, Vec3 p, float fp) {
  const float from_edge = std::min(std::fabs(p.x - s.edge_x[0]), std::fabs(p.x - s.edge_x[1]));
  if (from_edge < 0.16f) {  // kerb stone top, 1 m blocks
    const float j = std::fabs(p.z - std::round(p.z)) < 0.006f ? 0.6f : 1.0f;
    return s.paving->Sample(p.z * 0.5f, p.x * 0.5f, fp) * s.paving_tint * V(1.15f, 1.15f, 1.18f) * j;
  }
  return s.paving->Sample(p.x, p.z + s.tex_offset, fp) * s.paving_tint;
}

Mat Facade(const Scene& s, const Building& b, Vec3 p, Vec3 dn, Vec3 n, float fp) {
  Mat m;
  const float u = p.z - b.z0, y = p.y;
  const float tu = u + b.patch_u;  // each building its own patch
  if (y < 0.45f)
    m.albedo = s.paving->Sample(u, y * 2, fp) * V(0.75f, 0.74f, 0.72f);  // plinth
  else
    m.albedo = (b.material == 0 ? s.brick->Sample(tu, y, fp) : s.plaster->Sample(tu, y, fp)) * b.tint;
  if (y > b.height - 0.5f) m.albedo = m.albedo * 0.7f + b.frame_color * 0.15f;     // cornice
  float wl = 0, wr = 0, wb = 0, wt = 0;  // window rectangle in façade coordinates
  uint32_t wid = 0;
  bool door = false;
  if (y < b.ground_floor_h) {
    const int bays = b.bays;
    const float bw = b.bay_w;
    const int k = std::min(bays - 1, static_cast<int>(u / bw));
    wid = Hash2(k, -1, b.seed);
    door = (wid & 3u) == 0;
    wl = k * bw + (door ? bw * 0.5f - 0.6f : 0.6f);
    wr = k * bw + (door ? bw * 0.5f + 0.6f : bw - 0.6f);
    wb = door ? 0.0f : 0.7f;
    wt = door ? 2.3f : b.ground_floor_h - 0.7f;
  } else if (y < b.height - 0.8f) {
    const int floor = static_cast<int>((y - b.ground_floor_h) / b.floor_h);
    const float y0 = b.ground_floor_h + floor * b.floor_h;
    const int cols = b.win_cols;
    const float margin = b.win_margin;
    const int j = static_cast<int>(Floor((u - margin) / b.win_spacing));
    if (cols > 0 && j >= 0 && j < cols) {
      wl = margin + j * b.win_spacing + (b.win_spacing - b.win_w) * 0.5f;
      wr = wl + b.win_w;
      wb = y0 + 0.28f * b.floor_h;
      wt = std::min(wb + b.win_h, y0 + b.floor_h - 0.25f);
      wid = Hash2(j, floor, b.seed);
    }
  }
  if (wr > wl && u >= wl && u <= wr && y >= wb && y <= wt) {
    const float fw = door ? 0.09f : 0.07f;
    const float lx = u - wl, ly = y - wb, ww = wr - wl, wh = wt - wb;
    const bool frame = lx < fw || lx > ww - fw || ly < fw || ly > wh - fw ||
                       (!door && ww > 1.2f && std::fabs(lx - ww * 0.5f) < fw * 0.5f) ||
                       (!door && std::fabs(ly - wh * 0.7f) < fw * 0.4f);
    if (frame) {
      m.albedo = b.frame_color * (0.9f + 0.2f * ValueNoise(u * 20, y * 20, b.seed));
      m.spec = 0.05f;
      return m;
    }
    if (door) {
      m.albedo = V(0.22f, 0.14f, 0.08f) * (0.7f + 0.6f * HashUnit(wid)) *
                 (0.85f + 0.3f * ValueNoise(u * 30, y * 2, b.seed + 3));  // wood grain
      return m;
    }
    // Glass: the room behind (sometimes a lit or curtained one) plus a Fresnel sky reflection.
    const float r = HashUnit(Hash(wid + 17));
    Vec3 room = V(0.02f, 0.022f, 0.025f) * (1 + 2 * r);
    if (r > 0.7f) room = V(0.45f, 0.4f, 0.33f) * (0.3f + 0.4f * ValueNoise(lx * 4, ly * 4, wid)) *
                         (lx < ww * (0.3f + 0.4f * HashUnit(wid)) ? 1.0f : 0.4f);  // curtains
    const Vec3 refl = V(-dn.x, dn.y, dn.z);
    const float cosv = std::fabs(Dot(dn, n));
    const float fres = 0.08f + 0.92f * Pow2n(1 - cosv, 2) * (1 - cosv);
    m.albedo = V(0, 0, 0);
    m.emission = Mix(room, SkyColor(s, refl, false) * 0.9f, std::min(1.0f, fres + 0.25f));
    m.spec = 1.5f;
    m.shine = 8;
    return m;
  }
  // Sills below upper-floor windows.
  if (wr > wl && !door && u >= wl - 0.05f && u <= wr + 0.05f && y < wb && y > wb - 0.1f && y >= b.ground_floor_h)
    m.albedo = V(0.7f, 0.68f, 0.64f);
  return m;
}

// A vehicle's paint: its colour with flakes, or (photo textures) a photo tile placed at an
// offset of its own, mixed with a little of its colour.
Vec3 VehiclePhoto(const Scene& s, const Object& ob, Vec3 p, float fp) {
  const float du = static_cast<float>(ob.seed % 97u) * 0.53f, dv = static_cast<float>(ob.seed % 89u) * 0.29f;
  return s.vehicle_photo->Sample(p.x + p.z + du, p.y + dv, fp) * 0.8f + ob.color * 0.2f;
}

Mat Car(const Scene& s, const Object& ob, const Hit& h, Vec3 p, Vec3 dn, float fp) {
  Mat m;
  // Photo paint, or the body colour with metallic flakes (drawn only when they are painted).
  const Vec3 paint = s.vehicle_photo ? VehiclePhoto(s, ob, p, fp)
                                     : ob.color * (0.92f + 0.16f * Rand2(static_cast<int>(p.x * 300 + p.y * 170),
                                                                          static_cast<int>(p.z * 300), ob.seed));
  if (h.surface == Surface::kWheel) {
    const float wz = ob.center.z + (p.z < ob.center.z ? -0.34f : 0.34f) * ob.length;
    const float r = std::hypot(p.y - 0.32f, p.z - wz);
    const bool rim = std::fabs(h.n.x) > 0.5f && r < 0.2f;
    m.albedo = rim ? V(0.5f, 0.5f, 0.52f) : V(0.035f, 0.035f, 0.035f);
    m.spec = rim ? 0.6f : 0.05f;
    return m;
  }
  const float hw = ob.width * 0.5f;
  if (h.surface == Surface::kCarGlass) {
    const bool van = ob.box.hi.y > 1.7f;
    const float c0 = van ? ob.center.z - ob.length * 0.5f + 0.1f : ob.center.z - ob.length * 0.25f;
    const float c1 = van ? ob.center.z + ob.length * 0.225f : ob.center.z + ob.length * 0.175f;
    const bool pillar = std::fabs(h.n.x) > 0.5f && (p.z - c0 < 0.12f || c1 - p.z < 0.12f ||
                                                    std::fabs(p.z - (c0 + c1) * 0.5f) < 0.06f || van);
    const bool roof = h.n.y > 0.5f || p.y > ob.box.hi.y - 0.06f || p.y < ob.height + 0.05f;
    if (!pillar && !roof && !(van && std::fabs(h.n.z) < 0.5f && std::fabs(h.n.x) > 0.5f)) {
      const float cosv = std::fabs(Dot(dn, h.n));
      const float fres = 0.1f + 0.9f * Pow2n(1 - cosv, 2) * (1 - cosv);
      const Vec3 refl = dn - h.n * (2 * Dot(dn, h.n));
      m.albedo = V(0, 0, 0);
      m.emission = Mix(V(0.015f, 0.017f, 0.02f), SkyColor(s, refl, false) * 0.8f, std::min(1.0f, fres + 0.2f));
      m.spec = 2.0f;
      m.shine = 9;
      return m;
    }
  }
  m.albedo = paint;
  m.spec = 1.2f;
  m.shine = 7;
  m.reflect = 0.05f;
  if (p.y < 0.45f) m.albedo = V(0.04f, 0.04f, 0.045f);  // bumpers and sills
  if (std::fabs(h.n.z) > 0.5f && p.y > 0.6f && p.y < 0.78f && std::fabs(p.x - ob.center.x) > hw - 0.38f) {
    const bool rear = (h.n.z > 0) == ((ob.seed & 1u) != 0);
    m.albedo = rear ? V(0.55f, 0.03f, 0.02f) : V(0.85f, 0.85f, 0.8f);
    m.spec = 1.5f;
  }
  if (std::fabs(h.n.z) > 0.5f && p.y > 0.32f && p.y < 0.5f && std::fabs(p.x - ob.center.x) < 0.26f)
    m.albedo = V(0.7f, 0.7f, 0.65f);  // number plate
  return m;
}

Mat Glass(const Scene& s, Vec3 dn, Vec3 n) {
  Mat m;
  const float cosv = std::fabs(Dot(dn, n));
  const float fres = 0.1f + 0.9f * Pow2n(1 - cosv, 2) * (1 - cosv);
  const Vec3 refl = dn - n * (2 * Dot(dn, n));
  m.albedo = V(0, 0, 0);
  m.emission = Mix(V(0.015f, 0.017f, 0.02f), SkyColor(s, refl, false) * 0.8f, std::min(1.0f, fres + 0.2f));
  m.spec = 2.0f;
  m.shine = 9;
  return m;
}

// Trucks (cab, cargo box, chassis) and buses (window band, light roof).
Mat LargeVehicle(const Scene& s, const Object& ob, const Hit& h, Vec3 p, Vec3 dn, float fp) {
  Mat m;
  const bool truck = ob.kind == ObjectKind::kTruck;
  if (h.surface == Surface::kWheel) {
    m.albedo = std::fabs(h.n.x) > 0.5f ? V(0.25f, 0.25f, 0.27f) : V(0.035f, 0.035f, 0.035f);
    m.spec = 0.1f;
    return m;
  }
  const float hl = ob.length * 0.5f, front = ob.center.z + ob.heading * hl;
  const float from_front = std::fabs(front - p.z);
  const bool faces_front = h.n.z * ob.heading > 0.5f, faces_rear = h.n.z * ob.heading < -0.5f;
  const bool side = std::fabs(h.n.x) > 0.5f;
  const float edge = std::fabs(p.x - ob.center.x) - (ob.width * 0.5f - 0.3f);  // > 0 near the sides
  if (h.surface == Surface::kCargo) {
    const float rib = std::fabs(p.z * 1.6f - std::round(p.z * 1.6f)) < 0.06f ? 0.8f : 1.0f;
    m.albedo = s.vehicle_photo ? VehiclePhoto(s, ob, p, fp) * rib
                               : ob.color2 * rib * (0.9f + 0.15f * ValueNoise(p.z * 3, p.y * 3, ob.seed));
    if (faces_rear && p.y < 1.35f && edge > 0) m.albedo = V(0.6f, 0.04f, 0.03f);  // rear lights
    m.spec = 0.3f;
    return m;
  }
  if (truck) {
    if (p.y < 1.0f && from_front > 2.3f) {  // chassis, tank and fuel tanks
      m.albedo = V(0.07f, 0.07f, 0.075f);
      return m;
    }
    const bool window = p.y > ob.height - 1.15f && p.y < ob.height - 0.15f &&
                        (faces_front || (side && from_front < 1.6f && from_front > 0.15f));
    if (window) return Glass(s, dn, h.n);
  } else {
    const bool band = p.y > 1.25f && p.y < ob.height - 0.45f;
    const bool window = band && (side ? std::fabs(p.z - ob.center.z) < hl - 0.25f : edge < 0.2f || faces_front);
    if (window && !(side && std::fabs(std::fmod(std::fabs(p.z), 1.4f)) < 0.1f)) return Glass(s, dn, h.n);
    if (h.n.y > 0.5f) {
      m.albedo = ob.color2;
      return m;
    }
  }
  m.albedo = s.vehicle_photo ? VehiclePhoto(s, ob, p, fp)
                             : ob.color * (0.92f + 0.16f * ValueNoise(p.x * 20 + p.z * 20, p.y * 20, ob.seed));
  m.spec = 1.0f;
  m.shine = 7;
  m.reflect = 0.04f;
  if (p.y < 0.75f) m.albedo = V(0.05f, 0.05f, 0.055f);  // bumpers and skirts
  if ((faces_front || faces_rear) && p.y > 0.75f && p.y < 1.0f && edge > 0)
    m.albedo = faces_rear ? V(0.6f, 0.04f, 0.03f) : V(0.85f, 0.85f, 0.8f);
  return m;
}

}  // namespace

Vec3 SkyColor(const Scene& s, Vec3 dn, bool clouds) {
  const float e = std::max(dn.y, 0.0f);
  Vec3 c = Mix(s.sky_horizon, s.sky_zenith, std::sqrt(std::min(1.0f, e * 2.2f)));
  const float sd = std::max(0.0f, Dot(dn, s.sun_dir));
  c = c + s.sun_color * (0.08f * Pow2n(sd, 4) + 0.5f * Pow2n(sd, 9));
  if (clouds && e > 0.015f) {
    // A cloud deck: the direction projected onto a plane above, textured like a surface so
    // that its footprint (which grows as 1/e² towards the horizon) picks the mip level.
    const float k = 0.35f / e;
    const float cl = s.clouds->Sample(dn.x * k + s.tex_offset, dn.z * k, 0.35f / (e * e * static_cast<float>(s.fx))).x;
    const float cover = SmoothStep(0.45f, 0.8f, cl) * SmoothStep(0.015f, 0.08f, e);
    c = Mix(c, V(0.92f, 0.92f, 0.94f) * (0.85f + 0.3f * cl), cover * 0.85f);
  }
  if (dn.y < 0) c = s.haze_color;
  return c;
}

Vec3 ApplyHaze(const Scene& s, Vec3 c, float distance) {
  return Mix(c, s.haze_color, distance / (distance + 900.0f));
}

Vec3 ShadeHit(const Scene& s, const Hit& h, Vec3 p, Vec3 dn, float fp, float sun_vis) {
  Mat m;
  Vec3 n = h.n;
  switch (h.surface) {
    case Surface::kRoad: m.albedo = Road(s, p, fp); break;
    case Surface::kPavement: m.albedo = Pavement(s, p, fp); break;
    case Surface::kKerb: m.albedo = s.paving->Sample(p.z * 0.5f, p.y * 4, fp) * V(1.1f, 1.1f, 1.12f); break;
    case Surface::kFacade: m = Facade(s, s.buildings[h.side][h.index], p, dn, n, fp); break;
    case Surface::kSideWall: {
      const Building& b = s.buildings[h.side][h.index];
      m.albedo = (b.material == 0 ? s.brick->Sample(p.x, p.y, fp) : s.plaster->Sample(p.x, p.y, fp)) * b.tint * 0.9f;
      break;
    }
    case Surface::kCarBody:
    case Surface::kCarGlass:
    case Surface::kWheel:
    case Surface::kCargo: {
      const Object& ob = s.objects[h.index];
      m = ob.kind == ObjectKind::kCar ? Car(s, ob, h, p, dn, fp) : LargeVehicle(s, ob, h, p, dn, fp);
      break;
    }
    case Surface::kGrass: {
      const Vec3 f = s.foliage->Sample(p.x * 0.8f, p.z * 0.8f, fp);
      m.albedo = f * Mix(V(0.3f, 0.48f, 0.17f), V(0.55f, 0.5f, 0.3f), s.grass_tint_mix);
      break;
    }
    case Surface::kConcrete: {
      const Object& ob = s.objects[h.index];
      m.albedo = ob.color * (0.8f + 0.35f * Fbm(p.x * 1.5f + p.z * 1.5f, p.y * 1.5f, ob.seed, 3));
      break;
    }
    case Surface::kTrunk: {
      const Object& ob = s.objects[h.index];
      const float ang = std::atan2(p.z - ob.center.z, p.x - ob.center.x) * ob.height;
      m.albedo = V(0.23f, 0.17f, 0.12f) * (0.6f + 0.8f * Fbm(ang * 20, p.y * 3, ob.seed, 3));
      break;
    }
    case Surface::kFoliage: {
      const Object& ob = s.objects[h.index];
      const Vec3 f = s.foliage->Sample(p.x + 0.6f * p.z, p.y + 0.4f * p.z, fp);
      m.albedo = f * ob.color;
      // Leaves face every way: soften the sphere's normal, and let the texture's dark gaps
      // act as occlusion.
      n = Normalize(n + V(f.x - 0.4f, f.y - 0.4f, f.z - 0.3f) * 1.2f);
      if (Dot(n, dn) > 0) n = h.n;
      break;
    }
    case Surface::kPole: {
      const Object& ob = s.objects[h.index];
      m.albedo = ob.color * (0.9f + 0.2f * ValueNoise(p.y * 8, p.x * 40 + p.z * 40, ob.seed));
      m.spec = 0.5f;
      m.shine = 5;
      break;
    }
    case Surface::kSky: return SkyColor(s, dn);
  }
  const float ndl = std::max(0.0f, Dot(n, s.sun_dir));
  Vec3 c = m.albedo * (s.sun_color * (ndl * sun_vis) + s.sky_ambient * (0.55f + 0.45f * n.y) +
                       s.ground_bounce * (0.5f - 0.5f * n.y)) +
           m.emission;
  if (m.spec > 0 && sun_vis > 0 && ndl > 0) {
    const Vec3 hv = Normalize(s.sun_dir - dn);
    c = c + s.sun_color * (m.spec * 0.25f * Pow2n(std::max(0.0f, Dot(n, hv)), m.shine));
  }
  if (m.reflect > 0) {
    const float cosv = std::fabs(Dot(dn, n));
    const float fres = m.reflect + (1 - m.reflect) * Pow2n(1 - cosv, 2) * (1 - cosv);
    c = Mix(c, SkyColor(s, dn - n * (2 * Dot(dn, n)), false), fres * 0.6f);
  }
  return c;
}

void ToneMap(const Scene& s, Vec3 c, uint8_t* bgr) {
  // LUT over sqrt(x) so that dark values get fine steps: x in [0, 4).
  static const std::array<uint8_t, 2048> lut = [] {
    std::array<uint8_t, 2048> t{};
    for (int i = 0; i < 2048; ++i) {
      const double r = (i + 0.5) / 2048.0 * 2.0, x = r * r;
      const double m = x * (1 + x / 6.25) / (1 + x);  // Reinhard with white point 2.5
      t[i] = static_cast<uint8_t>(std::lround(255.0 * std::pow(std::min(1.0, m), 1 / 2.2)));
    }
    return t;
  }();
  const float k = s.exposure;
  c = c * s.white_balance;  // (1, 1, 1) unless the appearance is randomised
#if defined(__SSE2__)
  // The three channels at once; sqrtps is correctly rounded like sqrtss, so the result is
  // identical to the scalar path below.
  const __m128 x = _mm_max_ps(_mm_mul_ps(_mm_set_ps(0.0f, c.x, c.y, c.z), _mm_set1_ps(k)), _mm_setzero_ps());
  const __m128 r = _mm_min_ps(_mm_mul_ps(_mm_sqrt_ps(x), _mm_set1_ps(1024.0f)), _mm_set1_ps(2047.0f));
  alignas(16) int32_t i[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(i), _mm_cvttps_epi32(r));
  bgr[0] = lut[i[0]];
  bgr[1] = lut[i[1]];
  bgr[2] = lut[i[2]];
#else
  auto q = [&](float v) {
    const float r = std::sqrt(std::max(0.0f, v * k)) * 1024.0f;
    return lut[r >= 2047.0f ? 2047 : static_cast<int>(r)];
  };
  bgr[0] = q(c.z);
  bgr[1] = q(c.y);
  bgr[2] = q(c.x);
#endif
}

}  // namespace scat::synth
