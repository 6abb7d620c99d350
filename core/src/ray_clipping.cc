// The kept region of a frame: clip box, clip planes, near depth (ray_clipping.h).
#include "ray_clipping.h"

#include <algorithm>
#include <cmath>

namespace pcube {
namespace {

double PlaneValue(const ClipPlane& p, const Vec3& x) { return p.a * x[0] + p.b * x[1] + p.c * x[2] + p.d; }

// The smallest and largest of the linear function g·x + c over the box's corners.
void LinearRange(const Vec3& g, double c, const Box& b, double* lo, double* hi) {
  *lo = *hi = c;
  for (int a = 0; a < 3; ++a) {
    const double u = g[a] * b.lo[a], v = g[a] * b.hi[a];
    *lo += std::min(u, v);
    *hi += std::max(u, v);
  }
}

}  // namespace

Box DomainBox(Filter filter, const std::array<std::int64_t, 3>& dims) {
  Box b;
  for (int a = 0; a < 3; ++a) b.lo[a] = DomainLow(filter), b.hi[a] = DomainHigh(filter, dims[a]);
  return b;
}

KeptRegion::KeptRegion(const View& view, const Box& domain) : view_(view), domain_(domain) {
  has_box_ = view.has_clip_box;
  forward_index_ = view.inverse[2];
  depth_offset_ = -(forward_index_[0] * view.origin[0] + forward_index_[1] * view.origin[1] + forward_index_[2] * view.origin[2]);
  cuts_ = view.clipped;
  if (view.perspective()) {
    double nearest, farthest;
    LinearRange(forward_index_, depth_offset_, domain, &nearest, &farthest);
    // At or before the domain's nearest point (the default near: rounding aside), the near depth
    // cuts nothing off any box: every point of the domain lies at or beyond it.
    cuts_ |= !(view.near <= nearest + 1e-9 * (1 + std::fabs(nearest)));
  }
}

bool KeptRegion::Narrow(const Vec3& o, const Vec3& d, double* t0, double* t1) const {
  double lo = *t0, hi = *t1;
  if (view_.perspective()) lo = std::max(lo, view_.near);
  for (int a = 0; a < 3 && has_box_; ++a) {
    if (d[a] == 0) {
      if (o[a] < view_.keep_lo[a] || o[a] > view_.keep_hi[a]) return false;
      continue;
    }
    double ta = (view_.keep_lo[a] - o[a]) / d[a], tb = (view_.keep_hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    lo = std::max(lo, ta);
    hi = std::min(hi, tb);
  }
  // Plane i along the ray: f(t) = f(o) + t·(n·d) ≥ 0.
  for (const ClipPlane& p : view_.planes) {
    const double f0 = PlaneValue(p, o), slope = p.a * d[0] + p.b * d[1] + p.c * d[2];
    if (slope == 0) {
      if (f0 < 0) return false;
      continue;
    }
    const double at = -f0 / slope;
    if (slope > 0) {
      lo = std::max(lo, at);
    } else {
      hi = std::min(hi, at);
    }
  }
  *t0 = lo, *t1 = hi;
  return lo < hi;
}

bool KeptRegion::Outside(const Box& b) const {
  for (int a = 0; a < 3; ++a)
    if (b.hi[a] < view_.keep_lo[a] || b.lo[a] > view_.keep_hi[a]) return true;
  double lo, hi;
  for (const ClipPlane& p : view_.planes) {
    LinearRange({p.a, p.b, p.c}, p.d, b, &lo, &hi);
    if (hi < 0) return true;
  }
  if (view_.perspective()) {
    LinearRange(forward_index_, depth_offset_, b, &lo, &hi);
    if (hi < view_.near) return true;
  }
  return false;
}

bool KeptRegion::Touches(const Box& b) const {
  for (int a = 0; a < 3; ++a)
    if (!(b.lo[a] > view_.keep_lo[a] && b.hi[a] < view_.keep_hi[a])) return true;
  double lo, hi;
  for (const ClipPlane& p : view_.planes) {
    LinearRange({p.a, p.b, p.c}, p.d, b, &lo, &hi);
    if (!(lo > 0)) return true;
  }
  if (view_.perspective()) {
    LinearRange(forward_index_, depth_offset_, b, &lo, &hi);
    if (!(lo > view_.near)) return true;
  }
  return false;
}

void KeptRegion::Entry(const Vec3& o, const Vec3& d, double* t, int* surface, double* scale) const {
  const Box& domain = domain_;
  double entry = -1e300, unit = 1;
  int which = -1;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) continue;
    const double lo = std::max(domain.lo[a], view_.keep_lo[a]), hi = std::min(domain.hi[a], view_.keep_hi[a]);
    const double ta = ((d[a] > 0 ? lo : hi) - o[a]) / d[a];
    if (ta > entry) entry = ta, which = 2 + a, unit = std::fabs(d[a]);
  }
  if (view_.perspective() && view_.near > entry) {
    entry = view_.near, which = 5;
    // Depth is t itself; a voxel is about 1/|∇depth| of it.
    unit = 1 / std::sqrt(forward_index_[0] * forward_index_[0] + forward_index_[1] * forward_index_[1] +
                         forward_index_[2] * forward_index_[2]);
  }
  for (std::size_t i = 0; i < view_.planes.size(); ++i) {
    const ClipPlane& p = view_.planes[i];
    const double slope = p.a * d[0] + p.b * d[1] + p.c * d[2];
    if (!(slope > 0)) continue;
    const double at = -PlaneValue(p, o) / slope;
    if (at > entry) entry = at, which = 6 + static_cast<int>(i), unit = slope / std::sqrt(p.a * p.a + p.b * p.b + p.c * p.c);
  }
  *t = entry, *surface = which, *scale = unit;
}

}  // namespace pcube
