// A pixel's ray in one cube, as every walk computes it (internal to the renderer): the ray's
// parameter interval inside the cube and its segment in the cube's local coordinates (eq. 2),
// cut to what the clipping keeps (ray_clipping.h). Both walks call these, so that a (pixel,
// cube) pair has the same interval, segment and crossing whichever walk found it.
#pragma once

#include <algorithm>

#include "pcube/camera.h"
#include "pcube/kernel.h"
#include "ray_clipping.h"

namespace pcube {

// An orthographic view's rays as OrthographicPair reads them: the pixel steps, the direction
// and 1/dir per axis (0 where they do not move along it, the value CubeInterval computes for
// every ray, found once), side by side; and per axis the face of the cube [-½, ½]³ every ray
// enters by (−½ where dir > 0, ½ where dir < 0; the other one it leaves by), so that a ray's
// entry and exit need no comparison of the two.
struct OrthographicRays {
  double du[3], dv[3], dir[3], inv_dir[3], entry_face[3];
  explicit OrthographicRays(const View& view) {
    for (int i = 0; i < 3; ++i) du[i] = view.du[i], dv[i] = view.dv[i], dir[i] = view.dir[i];
    InverseDirection(dir, inv_dir);
    for (int i = 0; i < 3; ++i) entry_face[i] = inv_dir[i] > 0 ? -0.5 : 0.5;
  }
};

// The three steps of a pixel's orthographic ray against a cube whose centre projects to pixel
// (ac, bc) at ray parameter tc. The ray relative to the centre is q + s·dir with
// q = (px − ac)·du + (py − bc)·dv, so the interval [s0, s1] is relative to tc (t = tc + s).
inline void OrthographicOffset(const OrthographicRays& rays, int px, int py, double ac, double bc, double q[3]) {
  const double ea = static_cast<double>(px) - ac, eb = static_cast<double>(py) - bc;
  for (int i = 0; i < 3; ++i) q[i] = ea * rays.du[i] + eb * rays.dv[i];
}
// The interval where q + s·dir lies inside [-½, ½]³ (CubeIntervalInverse's values where that
// is true), and whether the ray crosses the cube: computed through without a branch on the
// ray, so that a caller testing many rays of a brick can keep or drop each one by its flag.
// (The branch on an axis the direction does not move along is the same for every ray.)
inline bool CubeEntryExit(const OrthographicRays& rays, const double q[3], double* s0, double* s1) {
  double lo = -1e300, hi = 1e300;
  bool inside = true;
  for (int i = 0; i < 3; ++i) {
    if (rays.inv_dir[i] == 0) {
      inside &= (q[i] >= -0.5) & (q[i] <= 0.5);
      continue;
    }
    const double enter = (rays.entry_face[i] - q[i]) * rays.inv_dir[i], leave = (-rays.entry_face[i] - q[i]) * rays.inv_dir[i];
    lo = enter > lo ? enter : lo;
    hi = leave < hi ? leave : hi;
  }
  *s0 = lo, *s1 = hi;
  return inside & (hi > lo);
}
// The ray's segment in the cube's local coordinates (eq. 2) from its interval.
template <typename T>
inline void OrthographicSegment(const OrthographicRays& rays, const double q[3], double s0, double s1, Segment<T>* seg) {
  for (int i = 0; i < 3; ++i) {
    seg->entry[i] = static_cast<T>(q[i] + s0 * rays.dir[i]);
    seg->delta[i] = static_cast<T>((s1 - s0) * rays.dir[i]);
  }
}

// The pair of pixel (px, py) and the cube: its interval (relative to tc) and segment. False
// when the ray misses the cube or what the clipping keeps of it.
template <typename T>
inline bool OrthographicPair(const OrthographicRays& rays, const View& view, const KeptRegion& kept, int px, int py, double ac,
                             double bc, double tc, double* s0, double* s1, Segment<T>* seg) {
  double q[3];
  OrthographicOffset(rays, px, py, ac, bc, q);
  if (!CubeEntryExit(rays, q, s0, s1)) return false;
  if (kept.Cuts()) {  // the kept interval, moved to t relative to the cube centre's tc
    double t0 = -1e300, t1 = 1e300;
    if (!kept.Narrow(view.RayOrigin(px, py), view.dir, &t0, &t1)) return false;
    *s0 = std::max(*s0, t0 - tc), *s1 = std::min(*s1, t1 - tc);
    if (!(*s0 < *s1)) return false;
  }
  OrthographicSegment(rays, q, *s0, *s1, seg);
  return true;
}

// Perspective: the ray of pixel (px, py) from the eye, o + t·d, against the cube [c − ½, c + ½]:
// with q = o − c, the interval where q + t·d lies in the unit cube (absolute t), never behind the
// near depth, cut to what the clipping keeps; the segment in local coordinates as above.
template <typename T>
inline bool EyePair(const View& view, const KeptRegion& kept, const double q[3], const Vec3& d, double* s0, double* s1,
                    Segment<T>* seg) {
  if (!CubeInterval(q, d.data(), s0, s1)) return false;
  *s0 = std::max(*s0, view.near);  // never behind the eye, whatever the rounding of the domain's depth
  if (!(*s0 < *s1) || (kept.Cuts() && !kept.Narrow(view.origin, d, s0, s1))) return false;
  for (int i = 0; i < 3; ++i) {
    seg->entry[i] = static_cast<T>(q[i] + *s0 * d[i]);
    seg->delta[i] = static_cast<T>((*s1 - *s0) * d[i]);
  }
  return true;
}

}  // namespace pcube
