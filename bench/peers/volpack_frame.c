/* One peer of pcube for bench/peers/peers.py: VolPack's shear-warp renderer (Lacroute and Levoy
 * 1994, Debian libvolpack1-dev) on a pre-classified volume, the route a VolPack user takes for
 * an isosurface: opacity a step ramp at the isovalue, normals from VolPack's own gradient
 * (vpVolumeNormals), the volume classified once (vpClassifyVolume, run-length encoded), then
 * vpRenderClassifiedVolume per frame. VolPack renders on one thread, 8-bit densities.
 *
 * Usage: volpack_frame RAW NX NY NZ SX SY SZ ISO DX DY DZ UX UY UZ SIZE FRAMES OUT.pgm
 *   RAW: NX·NY·NZ uint8 samples, x fastest. ISO: the isovalue in those 8-bit units.
 *   (DX, DY, DZ): view direction, (UX, UY, UZ): image up, both in world space (index × spacing).
 * Prints "frames_ms t1 t2 ..." and "classify_ms t" on stdout; writes the last frame (8-bit
 * luminance, row 0 on top) to OUT.pgm. The image spans the volume's largest world extent on
 * each side (VolPack's object space scales the largest extent to 1; the window is [-½, ½]). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <volpack.h>

typedef struct {
  short normal;          /* VolPack's encoded normal (shading field 0) */
  unsigned char density; /* the sample (classification field 1) */
  unsigned char gradient;/* gradient magnitude (unused by the ramp, required by the layout) */
} Voxel;

static double now_ms(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

static void check(vpContext *vpc, vpResult r, const char *what) {
  if (r != VP_OK) {
    fprintf(stderr, "volpack_frame: %s: %s\n", what, vpGetErrorString(vpGetError(vpc)));
    exit(2);
  }
}

static void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

static void normalize(double v[3]) {
  const double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  v[0] /= n, v[1] /= n, v[2] /= n;
}

int main(int argc, char **argv) {
  if (argc != 18) {
    fprintf(stderr, "usage: volpack_frame RAW NX NY NZ SX SY SZ ISO DX DY DZ UX UY UZ SIZE FRAMES OUT.pgm\n");
    return 2;
  }
  const int nx = atoi(argv[2]), ny = atoi(argv[3]), nz = atoi(argv[4]);
  const double sp[3] = {atof(argv[5]), atof(argv[6]), atof(argv[7])};
  const int iso = (int)ceil(atof(argv[8]));
  double f[3] = {atof(argv[9]), atof(argv[10]), atof(argv[11])};
  double up[3] = {atof(argv[12]), atof(argv[13]), atof(argv[14])};
  const int size = atoi(argv[15]), frames = atoi(argv[16]);
  if (nx < 2 || ny < 2 || nz < 2 || size < 1 || size > 4096 || frames < 1 || iso < 1 || iso > 255) {
    fprintf(stderr, "volpack_frame: bad arguments\n");
    return 2;
  }
  const size_t count = (size_t)nx * ny * nz;
  unsigned char *density = malloc(count);
  FILE *in = fopen(argv[1], "rb");
  if (!density || !in || fread(density, 1, count, in) != count) {
    fprintf(stderr, "volpack_frame: %s: cannot read %zu samples\n", argv[1], count);
    return 2;
  }
  fclose(in);

  vpContext *vpc = vpCreateContext();
  Voxel *dummy = NULL;
  check(vpc, vpSetVolumeSize(vpc, nx, ny, nz), "vpSetVolumeSize");
  check(vpc, vpSetVoxelSize(vpc, sizeof(Voxel), 3, 1, 1), "vpSetVoxelSize");
  check(vpc, vpSetVoxelField(vpc, 0, sizeof(short), vpFieldOffset(dummy, normal), VP_NORM_MAX), "normal field");
  check(vpc, vpSetVoxelField(vpc, 1, 1, vpFieldOffset(dummy, density), 255), "density field");
  check(vpc, vpSetVoxelField(vpc, 2, 1, vpFieldOffset(dummy, gradient), VP_GRAD_MAX), "gradient field");
  Voxel *voxels = malloc(count * sizeof(Voxel));
  check(vpc, vpSetRawVoxels(vpc, voxels, count * sizeof(Voxel), sizeof(Voxel), nx * sizeof(Voxel), (size_t)nx * ny * sizeof(Voxel)),
        "vpSetRawVoxels");
  check(vpc, vpVolumeNormals(vpc, density, count, 1, 2, 0), "vpVolumeNormals");

  /* Opacity: 0 below the isovalue, 1 from it on — the isosurface as a classification. */
  float ramp[256];
  for (int v = 0; v < 256; ++v) ramp[v] = v >= iso ? 1.0f : 0.0f;
  check(vpc, vpSetClassifierTable(vpc, 0, 1, ramp, sizeof(ramp)), "vpSetClassifierTable");
  check(vpc, vpSetd(vpc, VP_MIN_VOXEL_OPACITY, 0.05), "VP_MIN_VOXEL_OPACITY");
  const double c0 = now_ms();
  check(vpc, vpClassifyVolume(vpc), "vpClassifyVolume");
  const double classify_ms = now_ms() - c0;

  static float shade_table[VP_NORM_MAX + 1];
  check(vpc, vpSetLookupShader(vpc, 1, 1, 0, shade_table, sizeof(shade_table), 0, NULL, 0), "vpSetLookupShader");
  check(vpc, vpSetMaterial(vpc, VP_MATERIAL0, VP_AMBIENT, VP_BOTH_SIDES, 0.1, 0.1, 0.1), "material");
  check(vpc, vpSetMaterial(vpc, VP_MATERIAL0, VP_DIFFUSE, VP_BOTH_SIDES, 0.7, 0.7, 0.7), "material");
  check(vpc, vpSetMaterial(vpc, VP_MATERIAL0, VP_SPECULAR, VP_BOTH_SIDES, 0.2, 0.2, 0.2), "material");
  check(vpc, vpSetMaterial(vpc, VP_MATERIAL0, VP_SHINYNESS, VP_BOTH_SIDES, 20.0, 0.0, 0.0), "material");
  check(vpc, vpSetLight(vpc, VP_LIGHT0, VP_DIRECTION, 0.3, 0.3, 1.0), "light");
  check(vpc, vpSetLight(vpc, VP_LIGHT0, VP_COLOR, 1.0, 1.0, 1.0), "light");
  check(vpc, vpEnable(vpc, VP_LIGHT0, 1), "light");
  check(vpc, vpSetd(vpc, VP_MAX_RAY_OPACITY, 0.95), "VP_MAX_RAY_OPACITY");

  /* Model matrix: anisotropic voxels scaled to world proportions, then the world rotated so that
   * the view direction is VolPack's viewing axis (eye z; its eye frame, like pcube's right, up,
   * forward, is left-handed) and up is eye y. */
  double right[3];
  normalize(f), normalize(up);
  cross(f, up, right);
  normalize(right);
  cross(right, f, up);
  const double largest = fmax(fmax(nx * sp[0], ny * sp[1]), nz * sp[2]);
  const double largest_voxels = fmax(fmax((double)nx, (double)ny), (double)nz);
  vpMatrix4 m;
  memset(m, 0, sizeof(m));
  for (int a = 0; a < 3; ++a) {
    /* VolPack's object space already divides by the largest voxel count; world scale is
     * sp[a] / (largest / largest_voxels) so that the largest world extent spans 1. */
    const double s = sp[a] * largest_voxels / largest;
    m[0][a] = right[a] * s;
    m[1][a] = up[a] * s;
    m[2][a] = f[a] * s;
  }
  m[3][3] = 1;
  check(vpc, vpCurrentMatrix(vpc, VP_MODEL), "model");
  check(vpc, vpSetMatrix(vpc, m), "vpSetMatrix");
  check(vpc, vpCurrentMatrix(vpc, VP_PROJECT), "project");
  check(vpc, vpIdentityMatrix(vpc), "project");
  check(vpc, vpWindow(vpc, VP_PARALLEL, -0.5, 0.5, -0.5, 0.5, -0.5, 0.5), "vpWindow");
  check(vpc, vpCurrentMatrix(vpc, VP_MODEL), "model");
  unsigned char *image = malloc((size_t)size * size);
  check(vpc, vpSetImage(vpc, image, size, size, size, VP_LUMINANCE), "vpSetImage");
  check(vpc, vpShadeTable(vpc), "vpShadeTable");

  printf("frames_ms");
  for (int n = 0; n < frames; ++n) {
    const double t0 = now_ms();
    check(vpc, vpRenderClassifiedVolume(vpc), "vpRenderClassifiedVolume");
    printf(" %.3f", now_ms() - t0);
  }
  printf("\nclassify_ms %.1f\n", classify_ms);

  FILE *out = fopen(argv[17], "wb");
  if (!out) {
    fprintf(stderr, "volpack_frame: %s: cannot write\n", argv[17]);
    return 2;
  }
  fprintf(out, "P5\n%d %d\n255\n", size, size);
  /* VolPack's first scanline is the bottom of the image. */
  for (int y = size - 1; y >= 0; --y) fwrite(image + (size_t)y * size, 1, size, out);
  fclose(out);
  vpDestroyContext(vpc);
  return 0;
}
