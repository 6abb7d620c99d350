// View set-up: the camera's world-space frame → index-space rays (orthographic or perspective),
// and the clipping in index space.
#include "pcube/camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "pcube/internal/enum_names.h"

namespace pcube {
namespace {

// clang-format off
constexpr internal::EnumNames<CameraKind, 2> kCameraKinds{{{CameraKind::kOrthographic, "orthographic"},
                                                           {CameraKind::kPerspective, "perspective"}}};
// clang-format on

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

// The perspective settings, and that an orthographic camera was given none of them.
Status CheckPerspective(const CameraParams& cam) {
  if (cam.kind != CameraKind::kPerspective && cam.kind != CameraKind::kOrthographic) return Status::Error("--camera: unknown kind");
  if (cam.kind == CameraKind::kOrthographic) {
    if (cam.eye) return Status::Error("--eye: applies to --camera perspective only");
    if (cam.look_at) return Status::Error("--look-at: applies to --camera perspective only");
    if (cam.near) return Status::Error("--near: applies to --camera perspective only");
    return Status();
  }
  if (cam.eye && !Finite(*cam.eye)) return Status::Error("--eye: the eye must be a finite point");
  if (cam.look_at && !Finite(*cam.look_at)) return Status::Error("--look-at: the point must be finite");
  if (cam.look_at && !cam.eye) return Status::Error("--look-at: needs --eye (the view direction is look-at − eye)");
  if (!(cam.fov_deg > 0 && cam.fov_deg < 180))
    return Status::Error("--fov: the field of view must be between 0 and 180 degrees (exclusive)");
  if (cam.near && !(*cam.near >= 0 && *cam.near < 1e300)) return Status::Error("--near: must be a finite distance ≥ 0");
  return Status();
}

Status CheckClipping(const CameraParams& cam) {
  if (cam.clip_box) {
    const ClipBox& b = *cam.clip_box;
    if (!Finite(b.lo) || !Finite(b.hi)) return Status::Error("--clip-box: the corners must be finite");
    for (int a = 0; a < 3; ++a)
      if (!(b.lo[a] < b.hi[a])) return Status::Error("--clip-box: x0,y0,z0,x1,y1,z1 must have x0 < x1, y0 < y1 and z0 < z1");
  }
  if (cam.clip_planes.size() > static_cast<std::size_t>(kMaxClipPlanes)) {
    return Status::Error("--clip-plane: at most " + std::to_string(kMaxClipPlanes) + " planes");
  }
  for (const ClipPlane& p : cam.clip_planes) {
    if (!std::isfinite(p.a) || !std::isfinite(p.b) || !std::isfinite(p.c) || !std::isfinite(p.d)) {
      return Status::Error("--clip-plane: a,b,c,d must be finite");
    }
    if (p.a == 0 && p.b == 0 && p.c == 0) return Status::Error("--clip-plane: the normal a,b,c must not be zero");
  }
  return Status();
}

// The camera's orthonormal world frame (forward, right, up) after azimuth and elevation, or the
// option that makes it impossible. Depends on the options only, so the CLI checks it before it
// reads a volume.
Status CameraFrame(const CameraParams& cam, Vec3* forward, Vec3* right_out, Vec3* up_out) {
  auto zero = [](const Vec3& a) { return a[0] == 0 && a[1] == 0 && a[2] == 0; };
  PCUBE_RETURN_IF_ERROR(CheckPerspective(cam));
  Vec3 dir = cam.dir;
  if (cam.look_at) {
    dir = Add(*cam.look_at, Scale(*cam.eye, -1));
    if (!Finite(dir) || zero(dir)) return Status::Error("--look-at: the point must differ from --eye");
  }
  if (!Finite(dir) || zero(dir)) return Status::Error("--dir: the view direction must be a non-zero finite vector");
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
  Vec3 f = unit(dir);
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

std::string_view CameraKindName(CameraKind kind) { return internal::EnumName(kCameraKinds, kind); }
Result<CameraKind> ParseCameraKind(std::string_view name) { return internal::ParseEnum(kCameraKinds, "camera", name); }

Status ValidateCamera(const CameraParams& camera) {
  Vec3 f, r, u;
  PCUBE_RETURN_IF_ERROR(CameraFrame(camera, &f, &r, &u));
  return CheckClipping(camera);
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
  return MakeView(volume.dims(), volume.spacing(), volume.name(), cam);
}

Result<View> MakeView(const std::array<std::int64_t, 3>& dims, const std::array<double, 3>& spacing, const std::string& name,
                      const CameraParams& cam) {
  Vec3 f{}, right{}, up{};
  PCUBE_RETURN_IF_ERROR(CameraFrame(cam, &f, &right, &up));
  PCUBE_RETURN_IF_ERROR(CheckClipping(cam));
  if (Status s = CheckSpacing(spacing); !s.ok()) return Status::Error(name + ": " + s.message());
  View v;
  v.width = cam.width;
  v.height = cam.height;
  v.forward = f;
  v.right = right;
  v.up = up;
  // World lengths are measured in units of the largest spacing, so that only the spacings'
  // ratios (checked above) reach the arithmetic: a uniform spacing of 1e300 or 1e-300 gives the
  // same rays, hits and t as spacing 1 (t is in these units; world length = t · length_unit).
  const auto& given = spacing;
  v.length_unit = std::max({given[0], given[1], given[2]});
  const Vec3 sp{given[0] / v.length_unit, given[1] / v.length_unit, given[2] / v.length_unit};
  v.spacing = sp;
  // World-space domain box [-½, n-½]·spacing (the quadratic filter's; trilinear's lies inside).
  Vec3 centre{}, half{};
  for (int a = 0; a < 3; ++a) {
    const double lo = -0.5 * sp[a], hi = (static_cast<double>(dims[a]) - 0.5) * sp[a];
    centre[a] = 0.5 * (lo + hi);
    half[a] = 0.5 * (hi - lo);
  }
  const double radius = Norm(half);
  if (cam.kind == CameraKind::kPerspective) {
    // Direction through pixel (px, py): f + (px − (W−1)/2)·s·right − (py − (H−1)/2)·s·up, with
    // s the pixel's size at depth 1; its component along f is 1, so t is the depth.
    const double tan_v = std::tan(0.5 * cam.fov_deg * std::acos(-1.0) / 180);
    const double tan_short = cam.height <= cam.width ? tan_v : tan_v * cam.width / cam.height;
    v.pixel_size = 2 * tan_v / (cam.height * cam.zoom);
    Vec3 eye{};
    if (cam.eye) {
      for (int a = 0; a < 3; ++a) eye[a] = (*cam.eye)[a] / v.length_unit;
    } else {  // the bounding sphere seen under the shorter side's half angle: sin α = radius / distance
      const double distance = radius / std::sin(std::atan(tan_short));
      eye = Add(centre, Scale(f, -distance));
    }
    const Vec3 d00 = Add(Add(f, Scale(right, -0.5 * (cam.width - 1) * v.pixel_size)),
                         Scale(up, 0.5 * (cam.height - 1) * v.pixel_size));
    const Vec3 step_u = Scale(right, v.pixel_size), step_v = Scale(up, -v.pixel_size);
    for (int a = 0; a < 3; ++a) {
      v.origin[a] = eye[a] / sp[a];
      v.du[a] = step_u[a] / sp[a];
      v.dv[a] = step_v[a] / sp[a];
      v.dir[a] = d00[a] / sp[a];
    }
    // Depth is linear: the domain's smallest depth is that of one of its corners.
    double nearest = 1e300;
    for (int c = 0; c < 8; ++c) {
      Vec3 corner{};
      for (int a = 0; a < 3; ++a) corner[a] = centre[a] + ((c >> a) & 1 ? half[a] : -half[a]);
      nearest = std::min(nearest, Dot(Add(corner, Scale(eye, -1)), f));
    }
    v.kind = CameraKind::kPerspective;
    v.near = cam.near ? *cam.near / v.length_unit : std::max(0.0, nearest);
    const double centre_depth = Dot(Add(centre, Scale(eye, -1)), f);
    v.t_near = std::max(v.near, centre_depth - radius);
    v.t_far = std::max(v.t_near + 1e-9, centre_depth + radius);
  } else {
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
  }
  if (cam.clip_box) {
    v.keep_lo = cam.clip_box->lo;
    v.keep_hi = cam.clip_box->hi;
    v.has_clip_box = true;
  }
  v.planes = cam.clip_planes;
  v.clipped = cam.clip_box.has_value() || !cam.clip_planes.empty();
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
