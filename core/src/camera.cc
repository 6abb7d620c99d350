// Orthographic view set-up: world-space frame → index-space rays.
#include "pcube/camera.h"

#include <cmath>
#include <string>

namespace pcube {
namespace {

Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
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

}  // namespace

Result<View> MakeView(const Volume& volume, const CameraParams& cam) {
  if (!Finite(cam.dir) || Norm(cam.dir) == 0) return Status::Error("--dir: the view direction must be a non-zero finite vector");
  if (!Finite(cam.up) || Norm(cam.up) == 0) return Status::Error("--up: the up vector must be a non-zero finite vector");
  if (!(cam.zoom > 0) || !(cam.zoom <= 1e6)) return Status::Error("--zoom: must be a positive number up to 1e6");
  if (cam.width < 1 || cam.height < 1 || cam.width > 16384 || cam.height > 16384) {
    return Status::Error("--size: image width and height must be between 1 and 16384, got " +
                         std::to_string(cam.width) + "x" + std::to_string(cam.height));
  }
  if (!std::isfinite(cam.azimuth_deg) || !std::isfinite(cam.elevation_deg)) {
    return Status::Error("--azimuth/--elevation: must be finite");
  }
  Vec3 f = Scale(cam.dir, 1 / Norm(cam.dir));
  Vec3 up = Scale(cam.up, 1 / Norm(cam.up));
  Vec3 right = Cross(f, up);
  if (Norm(right) < 1e-9) return Status::Error("--up: the up vector is parallel to the view direction");
  right = Scale(right, 1 / Norm(right));
  up = Cross(right, f);
  const double deg = std::acos(-1.0) / 180.0;
  if (cam.azimuth_deg != 0) f = Rotate(f, up, cam.azimuth_deg * deg);
  if (cam.elevation_deg != 0) {
    right = Cross(f, up);
    right = Scale(right, 1 / Norm(right));
    f = Rotate(f, right, -cam.elevation_deg * deg);
  }
  right = Cross(f, up);
  if (Norm(right) < 1e-9) return Status::Error("--elevation: the view direction became parallel to up");
  right = Scale(right, 1 / Norm(right));
  up = Cross(right, f);

  View v;
  v.width = cam.width;
  v.height = cam.height;
  v.forward = f;
  v.right = right;
  v.up = up;
  const auto& sp = volume.spacing();
  v.spacing = {sp[0], sp[1], sp[2]};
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
