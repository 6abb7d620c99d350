// Phong shading with depth cueing (paper §3, "Shading"), in world space.
#pragma once

#include <array>

#include "pcube/camera.h"

namespace pcube {

struct ShadingParams {
  // Direction towards the light in camera space (right, up, towards the viewer).
  Vec3 light{-0.35, 0.45, 1.0};
  std::array<double, 3> material{0.93, 0.86, 0.74};  // bone-like, reads well on CT data
  std::array<double, 3> background{0.08, 0.09, 0.12};
  double ambient = 0.18, diffuse = 0.72, specular = 0.28, shininess = 24;
  double depth_cue = 0.45;  // 0: off; else the far side of the volume is darkened by this share
};

// Linear RGB of a hit with world-space outward unit normal n at ray parameter t.
std::array<double, 3> Shade(const ShadingParams& p, const View& view, const Vec3& normal_world, double t);
// Linear [0,1] → 8-bit sRGB (exact formula).
unsigned char ToSrgb8(double linear);

// The same shading for a whole frame, with the per-frame constants (light and half vectors,
// background colour) computed once and table look-ups for the specular power and the sRGB
// curve: agrees with Shade + ToSrgb8 within one 8-bit step.
class FrameShader {
 public:
  FrameShader(const ShadingParams& p, const View& view);
  // toward_viewer (world space, any length): the side the normal is turned to (two-sided
  // shading); by default the camera's, −forward (perspective frames pass each pixel's −ray).
  void ShadeHit(const Vec3& normal_world, double t, unsigned char* rgb, const Vec3* toward_viewer = nullptr) const;
  const unsigned char* background() const { return background_; }

 private:
  static constexpr int kSrgbTable = 4096, kPowTable = 1024;
  unsigned char Srgb(double linear) const;
  ShadingParams p_;
  Vec3 light_{}, view_{}, half_{};
  double t_near_ = 0, inv_depth_ = 0;
  unsigned char background_[3];
  const unsigned char* srgb_;  // the sRGB curve, one table per process (it has no parameters)
  float pow_[kPowTable + 2];   // x^shininess, rebuilt only when the shininess changes (per thread)
};

}  // namespace pcube
