// Cameras and clipping. The camera is set in world space (index × spacing) and turned into an
// index-space View; pixel (0,0) is the top-left one, px to the right, py down.
//  - Orthographic (the paper's: §4.2 needs every cube to project to the same template hexagon):
//    the ray through pixel (px, py) is  p(t) = origin + px·du + py·dv + t·dir.
//  - Perspective: every ray starts at the eye,  p(t) = origin + t·(dir + px·du + py·dv), with
//    dir + px·du + py·dv of unit length along the view axis, so t is the depth along it.
// For both, t is in world length units divided by View::length_unit (the largest spacing: only
// the spacings' ratios reach the arithmetic). Clipping keeps, in index coordinates, a box and
// the positive sides of up to six planes; with a perspective camera also the depths t ≥ near.
#pragma once

#include <array>
#include <optional>
#include <string_view>
#include <vector>

#include "pcube/filter.h"
#include "pcube/status.h"
#include "pcube/volume.h"

namespace pcube {

using Vec3 = std::array<double, 3>;

// Angle in degrees between unit vectors, as 2·asin(|a − b|/2): accurate down to rounding for
// tiny angles, where acos(a·b) cannot resolve less than ~1e-8 rad — or 3e-4 rad (0.02°) for
// vectors stored in float, which made identical normals differ by 0.02° in `pcube verify`.
double AngleDegrees(const Vec3& a, const Vec3& b);

enum class CameraKind { kOrthographic, kPerspective };
std::string_view CameraKindName(CameraKind kind);  // "orthographic", "perspective"
Result<CameraKind> ParseCameraKind(std::string_view name);

// The half-space a·x + b·y + c·z + d ≥ 0 kept by a clip plane, index coordinates.
struct ClipPlane {
  double a = 0, b = 0, c = 0, d = 0;
};
// The box [lo, hi] kept by a clip box, index coordinates.
struct ClipBox {
  Vec3 lo{}, hi{};
};
inline constexpr int kMaxClipPlanes = 6;

struct CameraParams {
  CameraKind kind = CameraKind::kOrthographic;
  Vec3 dir{0, 1, 0};         // where the camera looks (world space)
  Vec3 up{0, 0, 1};          // image up
  double azimuth_deg = 0;    // rotation of dir about up (right-handed), applied first
  double elevation_deg = 0;  // tilt of dir towards -up (camera above the object), then
  double zoom = 1;           // 1: the bounding sphere of the volume's domain fills the shorter image side
  int width = 512;
  int height = 512;
  // Perspective only. eye: world coordinates; without it the eye lies on the view axis through
  // the domain's centre, at the distance where the bounding sphere fills the shorter image side
  // (zoom then narrows the view, as a longer lens). look_at (needs eye): the view direction is
  // look_at − eye instead of dir. fov_deg: the vertical field of view. near: the smallest depth
  // counted along the view axis (world units); without it the domain's smallest depth, 0 when
  // the eye is inside. Past near a ray starting at or above the isovalue hits at near (a cap).
  std::optional<Vec3> eye;
  std::optional<Vec3> look_at;
  double fov_deg = 30;
  std::optional<double> near;
  // Clipping (either camera): rays start where they enter the kept region; a cut through the
  // material is a cap, shaded with the cutting face's normal.
  std::optional<ClipBox> clip_box;
  std::vector<ClipPlane> clip_planes;  // at most kMaxClipPlanes
};

struct View {
  int width = 0, height = 0;
  CameraKind kind = CameraKind::kOrthographic;
  // Index space (the header's two ray formulas).
  Vec3 origin{}, du{}, dv{}, dir{};
  // World space orthonormal frame (forward, right, up), pixel size in world units.
  Vec3 forward{}, right{}, up{};
  double pixel_size = 0;
  // Ray-parameter range covering the domain's bounding sphere (for depth cueing).
  double t_near = 0, t_far = 0;
  // The smallest t counted: perspective near, or −∞ (orthographic rays start outside the domain).
  double near = -1e300;
  // Clipping in index space: the kept box (±1e300 where no --clip-box) and planes.
  bool clipped = false;       // a clip box or plane was given
  bool has_clip_box = false;  // a clip box was given (keep_lo/keep_hi are its corners)
  Vec3 keep_lo{-1e300, -1e300, -1e300}, keep_hi{1e300, 1e300, 1e300};
  std::vector<ClipPlane> planes;
  // The volume's spacing divided by length_unit, its largest component (world = t · length_unit).
  Vec3 spacing{1, 1, 1};
  double length_unit = 1;
  // Rows of [du dv dir]^{-1}: the coordinates (x, y, z) of an index point p in that basis.
  std::array<Vec3, 3> inverse{};

  bool perspective() const { return kind == CameraKind::kPerspective; }
  // (x, y, z) with p = origin + x·du + y·dv + z·dir: orthographic, the pixel coordinates and
  // t; perspective, the pixel coordinates times the depth (x/z, y/z) and the depth z = t.
  void Project(const Vec3& p, double* x, double* y, double* z) const {
    const Vec3 q{p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]};
    *x = inverse[0][0] * q[0] + inverse[0][1] * q[1] + inverse[0][2] * q[2];
    *y = inverse[1][0] * q[0] + inverse[1][1] * q[1] + inverse[1][2] * q[2];
    *z = inverse[2][0] * q[0] + inverse[2][1] * q[1] + inverse[2][2] * q[2];
  }
  // The ray of pixel (a, b): p(t) = RayOrigin + t·RayDirection.
  Vec3 RayOrigin(double a, double b) const {
    if (perspective()) return origin;
    return {origin[0] + a * du[0] + b * dv[0], origin[1] + a * du[1] + b * dv[1], origin[2] + a * du[2] + b * dv[2]};
  }
  Vec3 RayDirection(double a, double b) const {
    if (!perspective()) return dir;
    return {dir[0] + a * du[0] + b * dv[0], dir[1] + a * du[1] + b * dv[1], dir[2] + a * du[2] + b * dv[2]};
  }
  Vec3 RayPoint(double a, double b, double t) const {
    if (perspective()) {
      const Vec3 d = RayDirection(a, b);
      return {origin[0] + t * d[0], origin[1] + t * d[1], origin[2] + t * d[2]};
    }
    return {origin[0] + a * du[0] + b * dv[0] + t * dir[0], origin[1] + a * du[1] + b * dv[1] + t * dir[1],
            origin[2] + a * du[2] + b * dv[2] + t * dir[2]};
  }
};

// Fails (message names the option) for a zero or non-finite direction, an up parallel to it,
// zoom outside (0, 1e6], image sizes outside 1..16384, a non-finite eye or look-at point, a
// look-at point at the eye or without one, fov outside (0, 180), near < 0, perspective settings
// with an orthographic camera, a clip box with hi < lo, more than six clip planes or one with a
// zero or non-finite normal, and for spacings CheckSpacing refuses.
Result<View> MakeView(const Volume& volume, const CameraParams& camera);
// The same view of a grid of `dims` samples with `spacing` (`name` for the messages): a brick of
// a larger grid (brick.h) is framed, projected and clipped as the whole grid is.
Result<View> MakeView(const std::array<std::int64_t, 3>& dims, const std::array<double, 3>& spacing, const std::string& name,
                      const CameraParams& camera);
// The checks of MakeView that need no volume (the CLI runs them before reading one).
Status ValidateCamera(const CameraParams& camera);
// Spacings the renderer supports: positive, finite, normal doubles whose smallest is at least
// kMinSpacingRatio times the largest. Their scale does not matter (MakeView divides it out).
inline constexpr double kMinSpacingRatio = 1e-6;
Status CheckSpacing(const std::array<double, 3>& spacing);

// Ray q + s·d against the box [-h, h] per axis (h = ½: the cube in local coordinates), given
// inv_d = 1/d per axis (0 where d is 0: that axis bounds q instead): the parameter interval
// [s0, s1] where the ray is inside. False when it misses or only touches. Callers that meet
// many rays of one direction find inv_d once.
inline bool BoxIntervalInverse(const double q[3], const double inv_d[3], const double h[3], double* s0, double* s1) {
  double lo = -1e300, hi = 1e300;
  for (int i = 0; i < 3; ++i) {
    if (inv_d[i] == 0) {
      if (q[i] < -h[i] || q[i] > h[i]) return false;
      continue;
    }
    double ta = (-h[i] - q[i]) * inv_d[i], tb = (h[i] - q[i]) * inv_d[i];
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
// 1/d per axis as BoxIntervalInverse reads it: 0 where d is 0.
inline void InverseDirection(const double d[3], double inv_d[3]) {
  for (int i = 0; i < 3; ++i) inv_d[i] = d[i] != 0 ? 1.0 / d[i] : 0.0;
}
inline bool BoxInterval(const double q[3], const double d[3], const double h[3], double* s0, double* s1) {
  double inv_d[3];
  InverseDirection(d, inv_d);
  return BoxIntervalInverse(q, inv_d, h, s0, s1);
}
// The cube in local coordinates ([-½, ½] per axis).
inline bool CubeIntervalInverse(const double q[3], const double inv_d[3], double* s0, double* s1) {
  static constexpr double kHalf[3] = {0.5, 0.5, 0.5};
  return BoxIntervalInverse(q, inv_d, kHalf, s0, s1);
}
inline bool CubeInterval(const double q[3], const double d[3], double* s0, double* s1) {
  double inv_d[3];
  InverseDirection(d, inv_d);
  return CubeIntervalInverse(q, inv_d, s0, s1);
}

}  // namespace pcube
