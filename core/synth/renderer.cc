#include "core/synth/renderer.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <thread>

#include "core/synth/intersect.h"
#include "core/synth/shading.h"

namespace scat::synth {
namespace {
constexpr int kTile = 16;
constexpr float kNear = 0.05f;

// Objects per screen tile in compressed-row form.
struct TileLists {
  std::vector<uint32_t> start;  // tiles + 1
  std::vector<uint16_t> items;
};

struct Camera {
  Vec3 o, r, down, f;
  float fx, fy, cx, cy;
  int w, h, tx, ty;
  std::vector<Vec3> col_r;  // per column u: r · (u - cx) / fx, the ray's horizontal part
};

// Conservative pixel rectangle of a box's part in front of the near plane; false when hidden.
bool ScreenRect(const Camera& c, const Aabb& b, float* u0, float* v0, float* u1, float* v1) {
  Vec3 pc[8];
  for (int i = 0; i < 8; ++i) {
    Vec3 q = V(i & 1 ? b.hi.x : b.lo.x, i & 2 ? b.hi.y : b.lo.y, i & 4 ? b.hi.z : b.lo.z) - c.o;
    pc[i] = V(Dot(q, c.r), Dot(q, c.down), Dot(q, c.f));
  }
  float umin = 1e30f, vmin = 1e30f, umax = -1e30f, vmax = -1e30f;
  bool any = false;
  auto add = [&](Vec3 p) {
    const float u = c.fx * p.x / p.z + c.cx, v = c.fy * p.y / p.z + c.cy;
    umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
    any = true;
  };
  for (int i = 0; i < 8; ++i) {
    if (pc[i].z >= kNear) add(pc[i]);
    for (int bit = 1; bit < 8; bit <<= 1) {  // the 12 edges, each once
      const int j = i | bit;
      if (j == i) continue;
      const Vec3 a = pc[i], e = pc[j];
      if ((a.z < kNear) != (e.z < kNear)) add(Mix(a, e, (kNear - a.z) / (e.z - a.z)));
    }
  }
  if (!any) return false;
  *u0 = umin - 1, *v0 = vmin - 1, *u1 = umax + 1, *v1 = vmax + 1;
  return *u1 >= 0 && *v1 >= 0 && *u0 <= c.w - 1 && *v0 <= c.h - 1;
}

void BinObjects(const Scene& s, const Camera& c, bool shadow_volumes, TileLists* out) {
  const int tiles = c.tx * c.ty;
  std::vector<std::array<int, 5>> rects;  // object, tile x0, y0, x1, y1
  const Vec3 L = s.sun_dir;
  for (size_t i = 0; i < s.objects.size(); ++i) {
    Aabb b = s.objects[i].box;
    const float zc = Dot(V(b.lo.x, 0, (b.lo.z + b.hi.z) * 0.5f) - c.o, c.f);
    if (zc < -60.0f || zc > s.options.lookahead_m + 60.0f) continue;
    float u0, v0, u1, v1;
    if (shadow_volumes) {
      // Receivers of this object's shadow lie in the convex hull of its box and the box
      // swept along -L down to the ground; when all 16 corners are in front of the camera
      // their projections bound it tightly, else fall back to the swept box's bounds.
      const float sweep = b.hi.y / L.y;
      bool front = true;
      float pu0 = 1e30f, pv0 = 1e30f, pu1 = -1e30f, pv1 = -1e30f;
      for (int k = 0; k < 16 && front; ++k) {
        Vec3 q = V(k & 1 ? b.hi.x : b.lo.x, k & 2 ? b.hi.y : b.lo.y, k & 4 ? b.hi.z : b.lo.z);
        if (k & 8) q = q - L * sweep;
        q = q - c.o;
        const float z = Dot(q, c.f);
        if (z < kNear) front = false;
        const float u = c.fx * Dot(q, c.r) / z + c.cx, v = c.fy * Dot(q, c.down) / z + c.cy;
        pu0 = std::min(pu0, u), pu1 = std::max(pu1, u), pv0 = std::min(pv0, v), pv1 = std::max(pv1, v);
      }
      if (front) {
        u0 = pu0 - 1, v0 = pv0 - 1, u1 = pu1 + 1, v1 = pv1 + 1;
        if (u1 < 0 || v1 < 0 || u0 > c.w - 1 || v0 > c.h - 1) continue;
      } else {
        const Vec3 lo = b.lo - L * sweep, hi = b.hi - L * sweep;
        b.lo = V(std::min(b.lo.x, lo.x), 0.0f, std::min(b.lo.z, lo.z));
        b.hi = V(std::max(b.hi.x, hi.x), b.hi.y, std::max(b.hi.z, hi.z));
        if (!ScreenRect(c, b, &u0, &v0, &u1, &v1)) continue;
      }
    } else if (!ScreenRect(c, b, &u0, &v0, &u1, &v1)) {
      continue;
    }
    auto tile = [](float p, int n) { return std::clamp(static_cast<int>(std::floor(p / kTile)), 0, n - 1); };
    rects.push_back({static_cast<int>(i), tile(u0, c.tx), tile(v0, c.ty), tile(u1, c.tx), tile(v1, c.ty)});
  }
  out->start.assign(tiles + 1, 0);
  for (const auto& r : rects)
    for (int y = r[2]; y <= r[4]; ++y)
      for (int x = r[1]; x <= r[3]; ++x) ++out->start[y * c.tx + x + 1];
  for (int t = 0; t < tiles; ++t) out->start[t + 1] += out->start[t];
  out->items.resize(out->start[tiles]);
  std::vector<uint32_t> fill(out->start.begin(), out->start.end() - 1);
  for (const auto& r : rects)
    for (int y = r[2]; y <= r[4]; ++y)
      for (int x = r[1]; x <= r[3]; ++x) out->items[fill[y * c.tx + x]++] = static_cast<uint16_t>(r[0]);
}

// Beyond the façade plane above a roof: walk the neighbouring buildings along z and hit the
// first side wall that rises above the ray. Returns t or a negative value (open sky).
float SideWallWalk(const Scene& s, int side, int bi, Vec3 o, Vec3 d, int* hit_building) {
  const auto& list = s.buildings[side];
  if (std::fabs(d.z) < 1e-9f) return -1;
  const float back = s.facade_x[side] + (side ? s.block_depth : -s.block_depth);
  for (int step = 0; step < 64; ++step) {
    const int next = bi + (d.z > 0 ? 1 : -1);
    if (next < 0 || next >= static_cast<int>(list.size())) return -1;
    const float zb = d.z > 0 ? list[bi].z1 : list[bi].z0;
    const float tb = (zb - o.z) / d.z;
    const float xb = o.x + tb * d.x, yb = o.y + tb * d.y;
    if ((side ? xb > back : xb < back) || yb > s.max_building_h) return -1;
    if (list[next].height > yb) {
      *hit_building = next;
      return tb;
    }
    bi = next;
  }
  return -1;
}

// Road, kerbs, pavements, façades and side walls.
void TraceStatic(const Scene& s, Vec3 o, Vec3 d, Hit* h) {
  if (d.y < 0) {
    const float tg = -o.y / d.y;
    const float xg = o.x + tg * d.x;
    if (xg >= s.edge_x[0] && xg <= s.edge_x[1]) {
      *h = {tg, V(0, 1, 0), Surface::kRoad, -1, 0};
    } else {
      const int side = xg > s.edge_x[1] ? 1 : 0;
      const float tp = (s.kerb_h - o.y) / d.y;
      const float xp = o.x + tp * d.x;
      if (side ? xp >= s.edge_x[1] : xp <= s.edge_x[0]) {
        const bool grass = s.open[side] && (side ? xp > s.facade_x[1] : xp < s.facade_x[0]);
        *h = {tp, V(0, 1, 0), grass ? Surface::kGrass : Surface::kPavement, -1, side};
      } else {
        const float tk = (s.edge_x[side] - o.x) / d.x;
        *h = {tk, V(side ? -1.f : 1.f, 0, 0), Surface::kKerb, -1, side};
      }
    }
  }
  if (std::fabs(d.x) < 1e-9f) return;
  const int side = d.x > 0 ? 1 : 0;
  const float tf = (s.facade_x[side] - o.x) / d.x;
  if (tf <= 0 || tf >= h->t) return;
  const float y = o.y + tf * d.y, z = o.z + tf * d.z;
  const int bi = s.FindBuilding(side, z);
  if (bi < 0) return;
  if (y <= s.buildings[side][bi].height) {
    *h = {tf, V(side ? -1.f : 1.f, 0, 0), Surface::kFacade, bi, side};
    return;
  }
  int hb = -1;
  const float tw = SideWallWalk(s, side, bi, o, d, &hb);
  if (tw > 0 && tw < h->t) *h = {tw, V(0, 0, d.z > 0 ? -1.f : 1.f), Surface::kSideWall, hb, side};
}

bool Shadowed(const Scene& s, Vec3 p, Vec3 inv_l, const uint16_t* casters, int n_casters) {
  const Vec3 L = s.sun_dir;
  if (std::fabs(L.x) > 1e-6f) {
    const int side = L.x > 0 ? 1 : 0;
    const float t = (s.facade_x[side] - p.x) / L.x;
    if (t > 1e-3f) {
      const int bi = s.FindBuilding(side, p.z + t * L.z);
      if (bi >= 0) {
        if (p.y + t * L.y < s.buildings[side][bi].height) return true;
        int hb;
        const Vec3 q = p + L * t;
        if (SideWallWalk(s, side, bi, q, L, &hb) > 0) return true;
      }
    }
  }
  for (int k = 0; k < n_casters; ++k)
    if (ObjectBoundsAdmit(s.objects[casters[k]].box, p, inv_l, 1e-3f, 1e30f) &&
        ObjectPartsBlock(s, casters[k], p, L, inv_l, 1e-3f))
      return true;
  return false;
}

// One row of pixels. Every pixel is a pure function of the scene and the camera, so rows
// can be rendered in any order, by any thread.
void RenderRow(const Scene& s, const Camera& c, const TileLists& prim, const TileLists& shad, int v,
               RenderedFrame* out) {
  const float max_depth = s.options.max_depth_m;
  const Vec3 inv_l = V(1.0f / s.sun_dir.x, 1.0f / s.sun_dir.y, 1.0f / s.sun_dir.z);
  uint8_t* bgr = out->bgr.ptr<uint8_t>(v);
  float* depth = out->depth.ptr<float>(v);
  uint8_t* label = out->label.ptr<uint8_t>(v);
  const float b = (v - c.cy) / c.fy;
  const Vec3 row_d = c.down * b;
  const int ty = v / kTile;
  for (int tx = 0; tx < c.tx; ++tx) {
    const int tile = ty * c.tx + tx;
    const uint16_t* objs = prim.items.data() + prim.start[tile];
    const int n_objs = static_cast<int>(prim.start[tile + 1] - prim.start[tile]);
    const uint16_t* casters = shad.items.data() + shad.start[tile];
    const int n_casters = static_cast<int>(shad.start[tile + 1] - shad.start[tile]);
    const int u0 = tx * kTile, n = std::min(c.w, u0 + kTile) - u0;
    // Three passes over the tile's pixels (primary hits, shadow rays, shading) rather than
    // one: the same arithmetic, but each pass's iterations are short and independent, so the
    // CPU overlaps neighbouring pixels instead of waiting on one pixel's long chain.
    Vec3 dirs[kTile];
    Hit hits[kTile];
    float vis[kTile];
    for (int i = 0; i < n; ++i) {
      const Vec3 d = dirs[i] = c.col_r[u0 + i] + row_d + c.f;
      Hit& h = hits[i];
      TraceStatic(s, c.o, d, &h);
      if (n_objs > 0) {
        const Vec3 inv = V(1.0f / d.x, 1.0f / d.y, 1.0f / d.z);
        for (int k = 0; k < n_objs; ++k)
          if (ObjectBoundsAdmit(s.objects[objs[k]].box, c.o, inv, kNear, h.t))
            IntersectObjectParts(s, objs[k], c.o, d, inv, kNear, &h);
      }
    }
    for (int i = 0; i < n; ++i) {
      const Hit& h = hits[i];
      vis[i] = 0;
      if (h.surface != Surface::kSky && Dot(h.n, s.sun_dir) > 0) {
        const Vec3 p = c.o + dirs[i] * h.t;
        vis[i] = Shadowed(s, p + h.n * 2e-3f, inv_l, casters, n_casters) ? 0.0f : 1.0f;
      }
    }
    for (int i = 0; i < n; ++i) {
      const int u = u0 + i;
      const Vec3 d = dirs[i];
      const Hit& h = hits[i];
      const float len = Length(d);
      const Vec3 dn = d * (1.0f / len);
      Vec3 col;
      if (h.surface == Surface::kSky) {
        col = SkyColor(s, dn);
        depth[u] = 0;
      } else {
        const Vec3 p = c.o + d * h.t;
        const float cosv = std::max(0.05f, std::fabs(Dot(dn, h.n)));
        const float fp = h.t * len / c.fx / std::sqrt(cosv);
        col = ApplyHaze(s, ShadeHit(s, h, p, dn, fp, vis[i]), h.t * len);
        depth[u] = h.t <= max_depth ? h.t : 0.0f;
      }
      label[u] = static_cast<uint8_t>(h.surface);
      ToneMap(s, col, bgr + 3 * u);
    }
  }
}
// The camera's look (randomize_appearance): lens blur, contrast, vignetting and sensor
// noise. Noise is a hash of the pixel, the frame time and the camera position, so it is
// deterministic and differs between frames and between the stereo pair.
void ApplyCameraLook(const Scene& s, const CameraState& cam, cv::Mat* bgr) {
  if (s.blur_sigma > 0) cv::GaussianBlur(*bgr, *bgr, cv::Size(0, 0), s.blur_sigma);
  const int w = bgr->cols, h = bgr->rows;
  const uint32_t salt = Hash(static_cast<uint32_t>(static_cast<int32_t>(cam.time * 16.0f)) ^
                             Hash(static_cast<uint32_t>(static_cast<int32_t>(cam.x * 1000.0f))) ^ s.noise_seed);
  const float hw = 0.5f * w, hh = 0.5f * h, inv_r2 = 1.0f / (hw * hw + hh * hh);
  for (int v = 0; v < h; ++v) {
    uint8_t* p = bgr->ptr<uint8_t>(v);
    for (int u = 0; u < w; ++u) {
      const float du = u + 0.5f - hw, dv = v + 0.5f - hh;
      const float gain = 1.0f - s.vignette * (du * du + dv * dv) * inv_r2;
      for (int ch = 0; ch < 3; ++ch) {
        // Two uniforms summed: a cheap, bounded bell around 0 with unit variance.
        const uint32_t hsh = Hash2(u * 3 + ch, v, salt);
        const float n = (HashUnit(hsh) + HashUnit(Hash(hsh)) - 1.0f) * 2.449f;
        const float x = ((p[3 * u + ch] - 127.5f) * s.contrast + 127.5f) * gain + n * s.noise_sigma;
        p[3 * u + ch] = static_cast<uint8_t>(std::clamp(x, 0.0f, 255.0f) + 0.5f);
      }
    }
  }
}

}  // namespace

Renderer::Renderer(const Scene* scene, RenderOptions options) : scene_(scene), options_(options) {}

RenderedFrame Renderer::Render(int frame) const { return RenderAt(scene_->trajectory.at(frame)); }

RenderedFrame Renderer::RenderAt(const CameraState& cam) const {
  RenderedFrame out;
  RenderInto(cam, &out);
  return out;
}

void Renderer::RenderInto(const CameraState& cam, RenderedFrame* out_frame) const {
  // Moving objects: a copy of the scene with them where they are at this frame's time.
  Scene placed;
  if (scene_->has_movers) {
    placed = *scene_;
    PlaceObjectsAt(*scene_, cam.time, &placed.objects);
  }
  const Scene& s = scene_->has_movers ? placed : *scene_;
  RenderedFrame& out = *out_frame;
  Camera c;
  c.o = V(cam.x, cam.y, cam.z);
  const CameraBasis basis = BasisOf(cam);
  c.r = basis.right;
  c.down = basis.down;
  c.f = basis.forward;
  c.fx = static_cast<float>(s.fx), c.fy = static_cast<float>(s.fy);
  c.cx = static_cast<float>(s.cx), c.cy = static_cast<float>(s.cy);
  c.w = s.options.width, c.h = s.options.height;
  c.tx = (c.w + kTile - 1) / kTile, c.ty = (c.h + kTile - 1) / kTile;
  c.col_r.resize(c.w);
  for (int u = 0; u < c.w; ++u) c.col_r[u] = c.r * ((u - c.cx) / c.fx);
  TileLists prim, shad;
  BinObjects(s, c, false, &prim);
  BinObjects(s, c, true, &shad);

  out.bgr.create(c.h, c.w, CV_8UC3);
  out.depth.create(c.h, c.w, CV_32FC1);
  out.label.create(c.h, c.w, CV_8UC1);
  int threads = options_.threads > 0 ? options_.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, c.h);
  // Rows handed out one at a time: fine enough that no worker idles at the end of a frame
  // (sky rows are far cheaper than road rows).
  std::atomic<int> next{0};
  auto work = [&] {
    for (int v; (v = next.fetch_add(1, std::memory_order_relaxed)) < c.h;) RenderRow(s, c, prim, shad, v, &out);
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (s.options.randomize_appearance) ApplyCameraLook(s, cam, &out.bgr);
}

}  // namespace scat::synth
