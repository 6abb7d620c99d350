// Phong shading with depth cueing (paper §3, "Shading"), in world space.
#pragma once

#include <array>
#include <cstdint>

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

// A frame's shading constants and tables (FrameShader), as the kernels' ShadePixels
// (kernel.h) reads them: world-space unit vectors towards the light, the viewer and their half
// vector; the depth cue's (t − t_near)·inv_depth; the tables of x^shininess at x = i / kPow
// (i = 0 … kPow + 1) and of 8-bit sRGB at (i + ½) / kSrgb (0 at i = 0; i = 0 … kSrgb), one
// channel value per 32-bit entry; the background packed as a pixel is (r | g << 8 | b << 16).
struct PixelShading {
  static constexpr int kSrgb = 4096, kPow = 1024;
  double light[3], viewer[3], half[3];
  double spacing[3];
  bool unit_spacing;  // spacing 1 on every axis: no division
  double t_near, inv_depth;
  double ambient, diffuse, specular, depth_cue;
  double material[3];
  const float* pow;
  const std::uint32_t* srgb;
  std::uint32_t background;
};

// The same shading for a whole frame, with the per-frame constants (light and half vectors,
// background colour) computed once and table look-ups for the specular power and the sRGB
// curve: agrees with Shade + ToSrgb8 within one 8-bit step.
class FrameShader {
 public:
  FrameShader(const ShadingParams& p, const View& view);
  FrameShader(const FrameShader&) = delete;  // its PixelShading points into it
  FrameShader& operator=(const FrameShader&) = delete;
  // toward_viewer (world space, any length): the side the normal is turned to (two-sided
  // shading); by default the camera's, −forward (perspective frames pass each pixel's −ray).
  void ShadeHit(const Vec3& normal_world, double t, unsigned char* rgb, const Vec3* toward_viewer = nullptr) const;
  // The constants and tables (pointing into this shader) a kernel's ShadePixels reads.
  const PixelShading& pixels() const { return k_; }

 private:
  PixelShading k_;
  float pow_[PixelShading::kPow + 2];  // x^shininess, rebuilt only when the shininess changes (per thread)
};

}  // namespace pcube
