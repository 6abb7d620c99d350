// Blinn–Phong shading with a directional light fixed to the camera, and depth cueing.
#include "pcube/shading.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace pcube {

std::array<double, 3> Shade(const ShadingParams& p, const View& view, const Vec3& n, double t) {
  // Light and view directions in world space.
  Vec3 l{}, v{};
  for (int i = 0; i < 3; ++i) {
    l[i] = p.light[0] * view.right[i] + p.light[1] * view.up[i] - p.light[2] * view.forward[i];
    v[i] = -view.forward[i];
  }
  const double ln = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
  for (double& x : l) x /= ln > 0 ? ln : 1;
  // Two-sided: a normal facing away from the viewer (a ray starting inside the material at the
  // domain boundary) is flipped.
  Vec3 nn = n;
  if (nn[0] * v[0] + nn[1] * v[1] + nn[2] * v[2] < 0) nn = {-n[0], -n[1], -n[2]};
  const double diff = std::max(0.0, nn[0] * l[0] + nn[1] * l[1] + nn[2] * l[2]);
  Vec3 hv{l[0] + v[0], l[1] + v[1], l[2] + v[2]};
  const double hl = std::sqrt(hv[0] * hv[0] + hv[1] * hv[1] + hv[2] * hv[2]);
  const double nh = hl > 0 ? std::max(0.0, (nn[0] * hv[0] + nn[1] * hv[1] + nn[2] * hv[2]) / hl) : 0;
  const double spec = diff > 0 ? p.specular * std::pow(nh, p.shininess) : 0;
  double depth = (t - view.t_near) / std::max(1e-12, view.t_far - view.t_near);
  depth = std::clamp(depth, 0.0, 1.0);
  const double cue = 1 - p.depth_cue * depth;
  std::array<double, 3> c{};
  for (int i = 0; i < 3; ++i) c[i] = cue * (p.material[i] * (p.ambient + p.diffuse * diff) + spec);
  return c;
}

unsigned char ToSrgb8(double x) {
  x = x > 0 ? (x < 1 ? x : 1.0) : 0.0;  // NaN → 0
  const double s = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
  return static_cast<unsigned char>(std::lround(s * 255));
}

FrameShader::FrameShader(const ShadingParams& p, const View& view) : p_(p) {
  for (int i = 0; i < 3; ++i) {
    light_[i] = p.light[0] * view.right[i] + p.light[1] * view.up[i] - p.light[2] * view.forward[i];
    view_[i] = -view.forward[i];
  }
  const double ln = std::sqrt(light_[0] * light_[0] + light_[1] * light_[1] + light_[2] * light_[2]);
  for (double& x : light_) x /= ln > 0 ? ln : 1;
  Vec3 h{light_[0] + view_[0], light_[1] + view_[1], light_[2] + view_[2]};
  const double hl = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
  for (int i = 0; i < 3; ++i) half_[i] = hl > 0 ? h[i] / hl : 0;
  t_near_ = view.t_near;
  inv_depth_ = 1 / std::max(1e-12, view.t_far - view.t_near);
  // The tables take thousands of pow calls to build, serial work at the start of a frame: the
  // sRGB table is built once, the power table once per shininess and thread.
  static const std::array<unsigned char, kSrgbTable + 1> srgb = [] {
    std::array<unsigned char, kSrgbTable + 1> table{};
    for (int i = 0; i <= kSrgbTable; ++i) table[i] = ToSrgb8((i + 0.5) / kSrgbTable);
    table[0] = ToSrgb8(0);
    return table;
  }();
  srgb_ = srgb.data();
  struct PowTable {
    double shininess = std::numeric_limits<double>::quiet_NaN();
    float value[kPowTable + 2];
  };
  thread_local PowTable powers;
  if (!(powers.shininess == p.shininess)) {
    for (int i = 0; i <= kPowTable + 1; ++i)
      powers.value[i] = static_cast<float>(std::pow(std::min(1.0, double(i) / kPowTable), p.shininess));
    powers.shininess = p.shininess;
  }
  std::memcpy(pow_, powers.value, sizeof(pow_));
  for (int i = 0; i < 3; ++i) background_[i] = ToSrgb8(p.background[i]);
}

[[gnu::always_inline]] inline unsigned char FrameShader::Srgb(double x) const {
  // Written so that NaN maps to 0: std::clamp passes NaN through, and a NaN cast to an index
  // is undefined (it crashed on a NaN normal).
  const double c = (x > 0 ? (x < 1 ? x : 1.0) : 0.0) * kSrgbTable;
  return srgb_[static_cast<int>(c)];
}

void FrameShader::ShadeHit(const Vec3& n, double t, unsigned char* rgb, const Vec3* toward_viewer) const {
  Vec3 nn = n;
  const Vec3& viewer = toward_viewer != nullptr ? *toward_viewer : view_;
  if (nn[0] * viewer[0] + nn[1] * viewer[1] + nn[2] * viewer[2] < 0) nn = {-n[0], -n[1], -n[2]};
  const double diff = std::max(0.0, nn[0] * light_[0] + nn[1] * light_[1] + nn[2] * light_[2]);
  const double dot_half = nn[0] * half_[0] + nn[1] * half_[1] + nn[2] * half_[2];
  const double nh = dot_half > 0 ? (dot_half < 1 ? dot_half : 1.0) : 0.0;  // NaN → 0: it indexes pow_
  double spec = 0;
  if (diff > 0) {
    const double x = nh * kPowTable;
    const int i = static_cast<int>(x);
    spec = p_.specular * (pow_[i] + (x - i) * (pow_[i + 1] - pow_[i]));
  }
  const double d = (t - t_near_) * inv_depth_;
  const double depth = d > 0 ? (d < 1 ? d : 1.0) : 0.0;
  const double cue = 1 - p_.depth_cue * depth;
  for (int i = 0; i < 3; ++i) rgb[i] = Srgb(cue * (p_.material[i] * (p_.ambient + p_.diffuse * diff) + spec));
}

}  // namespace pcube
