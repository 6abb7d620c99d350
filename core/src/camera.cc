// Orthographic view set-up: world-space frame → index-space rays.
#include "pcube/camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace pcube {
namespace {

Vec3 Cross(const Vec3& a, const Vec3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double Dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double Norm(const Vec3& a) { return std::sqrt(Dot(a, a)); }
Vec3 Scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
Vec3 Add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
bool Finite(const Vec3& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); }

// Rodrigues rotation of v about unit axis k by angle (radians).
Vec3 Rotate(const Vec3& v, const Vec3& k, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return Add(Add(Scale(v, c), Scale(Cross(k, v), s)), Scale(k, Dot(k, v) * (1 - c)));
}

// The camera's orthonormal world frame (forward, right, up) after azimuth and elevation, or the
// option that makes it impossible. Depends on the options only, so the CLI checks it before it
// reads a volume.
Status CameraFrame(const CameraParams& cam, Vec3* forward, Vec3* right_out, Vec3* up_out) {
  auto zero = [](const Vec3& a) { return a[0] == 0 && a[1] == 0 && a[2] == 0; };
  if (!Finite(cam.dir) || zero(cam.dir)) return Status::Error("--dir: the view direction must be a non-zero finite vector");
  if (!Finite(cam.up) || zero(cam.up)) return Status::Error("--up: the up vector must be a non-zero finite vector");
  if (!(cam.zoom > 0) || !(cam.zoom <= 1e6)) return Status::Error("--zoom: must be a positive number up to 1e6");
  if (cam.width < 1 || cam.height < 1 || cam.width > 16384 || cam.height > 16384) {
    return Status::Error("--size: image width and height must be between 1 and 16384, got " + std::to_string(cam.width) + "x" +
                         std::to_string(cam.height));
  }
  if (!std::isfinite(cam.azimuth_deg) || !std::isfinite(cam.elevation_deg)) {
    return Status::Error("--azimuth/--elevation: must be finite");
  }
  // The norm of a vector with huge or tiny components overflows or underflows: those are
  // scaled by their largest component first.
  auto unit = [](const Vec3& a) {
    const double n = Norm(a);
    if (n > 1e-150 && n < 1e150) return Scale(a, 1 / n);
    const double m = std::max({std::fabs(a[0]), std::fabs(a[1]), std::fabs(a[2])});
    const Vec3 b = Scale(a, 1 / m);
    return Scale(b, 1 / Norm(b));
  };
  Vec3 f = unit(cam.dir);
  Vec3 up = unit(cam.up);
  if (!Finite(f) || !Finite(up)) return Status::Error("--dir/--up: cannot be normalised");
  Vec3 right = Cross(f, up);
  if (Norm(right) < 1e-9) return Status::Error("--up: the up vector is parallel to the view direction");
  right = Scale(right, 1 / Norm(right));
  up = Cross(right, f);
  const double deg = std::acos(-1.0) / 180.0;
  if (cam.azimuth_deg != 0) f = Rotate(f, up, std::fmod(cam.azimuth_deg, 360.0) * deg);
  if (cam.elevation_deg != 0) {
    right = Cross(f, up);
    right = Scale(right, 1 / Norm(right));
    f = Rotate(f, right, -std::fmod(cam.elevation_deg, 360.0) * deg);
  }
  right = Cross(f, up);
  if (Norm(right) < 1e-9) return Status::Error("--elevation: the view direction became parallel to up");
  right = Scale(right, 1 / Norm(right));
  up = Cross(right, f);
  *forward = f, *right_out = right, *up_out = up;
  return Status();
}

}  // namespace

Status ValidateCamera(const CameraParams& camera) {
  Vec3 f, r, u;
  return CameraFrame(camera, &f, &r, &u);
}

Status CheckSpacing(const std::array<double, 3>& sp) {
  for (double s : sp) {
    if (!(s >= std::numeric_limits<double>::min()) || !std::isfinite(s)) {
      char text[160];
      std::snprintf(text, sizeof text, "spacing %g %g %g: every axis must be a positive, finite, normal number", sp[0], sp[1], sp[2]);
      return Status::Error(text);
    }
  }
  const double lo = std::min({sp[0], sp[1], sp[2]}), hi = std::max({sp[0], sp[1], sp[2]});
  if (lo < hi * kMinSpacingRatio) {
    char text[160];
    std::snprintf(text, sizeof text, "spacing %g %g %g: the axes' spacings differ by more than the supported factor of %g", sp[0],
                  sp[1], sp[2], 1 / kMinSpacingRatio);
    return Status::Error(text);
  }
  return Status();
}

Result<View> MakeView(const Volume& volume, const CameraParams& cam) {
  Vec3 f{}, right{}, up{};
  PCUBE_RETURN_IF_ERROR(CameraFrame(cam, &f, &right, &up));
  if (Status s = CheckSpacing(volume.spacing()); !s.ok()) return Status::Error(volume.name() + ": " + s.message());
  View v;
  v.width = cam.width;
  v.height = cam.height;
  v.forward = f;
  v.right = right;
  v.up = up;
  // World lengths are measured in units of the largest spacing, so that only the spacings'
  // ratios (checked above) reach the arithmetic: a uniform spacing of 1e300 or 1e-300 gives the
  // same rays, hits and t as spacing 1 (t is in these units; world length = t · length_unit).
  const auto& given = volume.spacing();
  v.length_unit = std::max({given[0], given[1], given[2]});
  const Vec3 sp{given[0] / v.length_unit, given[1] / v.length_unit, given[2] / v.length_unit};
  v.spacing = sp;
  // World-space domain box [-½, n-½]·spacing (the quadratic filter's; trilinear's lies inside).
  Vec3 centre{}, half{};
  for (int a = 0; a < 3; ++a) {
    const double lo = -0.5 * sp[a], hi = (static_cast<double>(volume.dims()[a]) - 0.5) * sp[a];
    centre[a] = 0.5 * (lo + hi);
    half[a] = 0.5 * (hi - lo);
  }
  const double radius = Norm(half);
  v.pixel_size = 2 * radius / (std::min(cam.width, cam.height) * cam.zoom);
  const double distance = radius * 1.05 + 1;  // the origin plane lies outside the volume
  const Vec3 origin_world = Add(Add(Add(centre, Scale(f, -distance)), Scale(right, -0.5 * (cam.width - 1) * v.pixel_size)),
                                Scale(up, 0.5 * (cam.height - 1) * v.pixel_size));
  for (int a = 0; a < 3; ++a) {
    v.origin[a] = origin_world[a] / sp[a];
    v.du[a] = right[a] * v.pixel_size / sp[a];
    v.dv[a] = -up[a] * v.pixel_size / sp[a];
    v.dir[a] = f[a] / sp[a];
  }
  v.t_near = distance - radius;
  v.t_far = distance + radius;
  // Inverse of the columns [du dv dir] by the adjugate.
  const Vec3& c0 = v.du;
  const Vec3& c1 = v.dv;
  const Vec3& c2 = v.dir;
  const Vec3 r0 = Cross(c1, c2), r1 = Cross(c2, c0), r2 = Cross(c0, c1);
  const double det = Dot(c0, r0);
  v.inverse = {Scale(r0, 1 / det), Scale(r1, 1 / det), Scale(r2, 1 / det)};
  return v;
}

double AngleDegrees(const Vec3& a, const Vec3& b) {
  const double d = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
  return 2 * std::asin(std::min(1.0, d / 2)) * 180 / std::acos(-1.0);
}

}  // namespace pcube
