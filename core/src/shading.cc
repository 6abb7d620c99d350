// Blinn–Phong shading with a directional light fixed to the camera, and depth cueing.
#include "pcube/shading.h"

#include "pcube/internal/kernel_reference.h"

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

FrameShader::FrameShader(const ShadingParams& p, const View& view) {
  Vec3 light{}, viewer{};
  for (int i = 0; i < 3; ++i) {
    light[i] = p.light[0] * view.right[i] + p.light[1] * view.up[i] - p.light[2] * view.forward[i];
    viewer[i] = -view.forward[i];
  }
  const double ln = std::sqrt(light[0] * light[0] + light[1] * light[1] + light[2] * light[2]);
  for (double& x : light) x /= ln > 0 ? ln : 1;
  Vec3 h{light[0] + viewer[0], light[1] + viewer[1], light[2] + viewer[2]};
  const double hl = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
  for (int i = 0; i < 3; ++i) {
    k_.light[i] = light[i], k_.viewer[i] = viewer[i];
    k_.half[i] = hl > 0 ? h[i] / hl : 0;
    k_.spacing[i] = view.spacing[i];
    k_.material[i] = p.material[i];
  }
  k_.unit_spacing = view.spacing[0] == 1 && view.spacing[1] == 1 && view.spacing[2] == 1;
  k_.t_near = view.t_near;
  k_.inv_depth = 1 / std::max(1e-12, view.t_far - view.t_near);
  k_.ambient = p.ambient, k_.diffuse = p.diffuse, k_.specular = p.specular, k_.depth_cue = p.depth_cue;
  // The tables take thousands of pow calls to build, serial work at the start of a frame: the
  // sRGB table is built once, the power table once per shininess and thread.
  static const std::array<std::uint32_t, PixelShading::kSrgb + 1> srgb = [] {
    std::array<std::uint32_t, PixelShading::kSrgb + 1> table{};
    for (int i = 0; i <= PixelShading::kSrgb; ++i) table[i] = ToSrgb8((i + 0.5) / PixelShading::kSrgb);
    table[0] = ToSrgb8(0);
    return table;
  }();
  k_.srgb = srgb.data();
  struct PowTable {
    double shininess = std::numeric_limits<double>::quiet_NaN();
    float value[PixelShading::kPow + 2];
  };
  thread_local PowTable powers;
  if (!(powers.shininess == p.shininess)) {
    for (int i = 0; i <= PixelShading::kPow + 1; ++i)
      powers.value[i] = static_cast<float>(std::pow(std::min(1.0, double(i) / PixelShading::kPow), p.shininess));
    powers.shininess = p.shininess;
  }
  std::memcpy(pow_, powers.value, sizeof(pow_));
  k_.pow = pow_;
  k_.background = 0;
  for (int i = 0; i < 3; ++i) {
    k_.background |= std::uint32_t{ToSrgb8(p.background[i])} << (8 * i);
  }
}

void FrameShader::ShadeHit(const Vec3& n, double t, unsigned char* rgb, const Vec3* toward_viewer) const {
  const Vec3 viewer = toward_viewer != nullptr ? *toward_viewer : Vec3{k_.viewer[0], k_.viewer[1], k_.viewer[2]};
  UnpackRgb(ShadeNormalRef(k_, n, t, viewer), rgb);
}

}  // namespace pcube
