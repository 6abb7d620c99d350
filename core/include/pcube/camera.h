// Orthographic camera (paper §4.2 needs orthographic views: every cube projects to the same
// template hexagon). The camera is set in world space (index × spacing) and turned into an
// index-space View: ray through pixel (px, py) is  p(t) = origin + px·du + py·dv + t·dir,
// pixel (0,0) the top-left one, px to the right, py down, t in world length units divided by
// View::length_unit (the largest spacing: only the spacings' ratios reach the arithmetic).
#pragma once

#include <array>

#include "pcube/filter.h"
#include "pcube/status.h"
#include "pcube/volume.h"

namespace pcube {

using Vec3 = std::array<double, 3>;

// Angle in degrees between unit vectors, as 2·asin(|a − b|/2): accurate down to rounding for
// tiny angles, where acos(a·b) cannot resolve less than ~1e-8 rad — or 3e-4 rad (0.02°) for
// vectors stored in float, which made identical normals differ by 0.02° in `pcube verify`.
double AngleDegrees(const Vec3& a, const Vec3& b);

struct CameraParams {
  Vec3 dir{0, 1, 0};         // where the camera looks (world space)
  Vec3 up{0, 0, 1};          // image up
  double azimuth_deg = 0;    // rotation of dir about up (right-handed), applied first
  double elevation_deg = 0;  // tilt of dir towards -up (camera above the object), then
  double zoom = 1;           // 1: the bounding sphere of the volume's domain fills the shorter image side
  int width = 512;
  int height = 512;
};

struct View {
  int width = 0, height = 0;
  // Index space.
  Vec3 origin{}, du{}, dv{}, dir{};
  // World space orthonormal frame (forward, right, up), pixel size in world units.
  Vec3 forward{}, right{}, up{};
  double pixel_size = 0;
  // Ray-parameter range covering the domain's bounding sphere (for depth cueing).
  double t_near = 0, t_far = 0;
  // The volume's spacing divided by length_unit, its largest component (world = t · length_unit).
  Vec3 spacing{1, 1, 1};
  double length_unit = 1;
  // Rows of [du dv dir]^{-1}: pixel coordinates (a, b) and ray parameter t of an index point.
  std::array<Vec3, 3> inverse{};

  // (a, b, t) with p = origin + a·du + b·dv + t·dir.
  void Project(const Vec3& p, double* a, double* b, double* t) const {
    const Vec3 q{p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]};
    *a = inverse[0][0] * q[0] + inverse[0][1] * q[1] + inverse[0][2] * q[2];
    *b = inverse[1][0] * q[0] + inverse[1][1] * q[1] + inverse[1][2] * q[2];
    *t = inverse[2][0] * q[0] + inverse[2][1] * q[1] + inverse[2][2] * q[2];
  }
  Vec3 RayPoint(double a, double b, double t) const {
    return {origin[0] + a * du[0] + b * dv[0] + t * dir[0], origin[1] + a * du[1] + b * dv[1] + t * dir[1],
            origin[2] + a * du[2] + b * dv[2] + t * dir[2]};
  }
};

// Fails (message names the option) for a zero or non-finite direction, an up parallel to it,
// zoom outside (0, 1e6], or image sizes outside 1..16384, and for spacings CheckSpacing refuses.
Result<View> MakeView(const Volume& volume, const CameraParams& camera);
// The checks of MakeView that need no volume (the CLI runs them before reading one).
Status ValidateCamera(const CameraParams& camera);
// Spacings the renderer supports: positive, finite, normal doubles whose smallest is at least
// kMinSpacingRatio times the largest. Their scale does not matter (MakeView divides it out).
inline constexpr double kMinSpacingRatio = 1e-6;
Status CheckSpacing(const std::array<double, 3>& spacing);

// Ray q + s·d against the box [-h, h] per axis (h = ½: the cube in local coordinates): the
// parameter interval [s0, s1] where the ray is inside. False when it misses or only touches.
inline bool BoxInterval(const double q[3], const double d[3], const double h[3], double* s0, double* s1) {
  double lo = -1e300, hi = 1e300;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) {
      if (q[i] < -h[i] || q[i] > h[i]) return false;
      continue;
    }
    const double inv = 1.0 / d[i];
    double ta = (-h[i] - q[i]) * inv, tb = (h[i] - q[i]) * inv;
    if (ta > tb) {
      const double x = ta;
      ta = tb;
      tb = x;
    }
    if (ta > lo) lo = ta;
    if (tb < hi) hi = tb;
  }
  *s0 = lo;
  *s1 = hi;
  return hi > lo;
}
inline bool CubeInterval(const double q[3], const double d[3], double* s0, double* s1) {
  static constexpr double kHalf[3] = {0.5, 0.5, 0.5};
  return BoxInterval(q, d, kHalf, s0, s1);
}

}  // namespace pcube
