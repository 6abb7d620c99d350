// Template hexagon, pixel lists per sub-pixel position and the precomputed ray table (§4.2).
#include "pcube/internal/quantization.h"
#include "pcube/internal/kernel_reference.h"

#include <cmath>
#include <stdexcept>

namespace pcube {

HexagonBounds TemplateHexagon(const View& view) {
  // The projection of the cube [-½,½]³ spans ±½ Σ_i |inverse[row][i]| around the centre.
  HexagonBounds h;
  double ea = 0, eb = 0;
  for (int i = 0; i < 3; ++i) {
    ea += 0.5 * std::fabs(view.inverse[0][i]);
    eb += 0.5 * std::fabs(view.inverse[1][i]);
  }
  h.a_min = -ea, h.a_max = ea, h.b_min = -eb, h.b_max = eb;
  return h;
}

template <typename T>
QuantizedRays<T>::QuantizedRays(const View& view, int subdivisions, int rays, bool with_k) {
  Build(view, subdivisions, rays, with_k);
}

template <typename T>
bool QuantizedRays<T>::Build(const View& view, int subdivisions, int rays, bool with_k, const RowRunner& parallel_rows) {
  const Key key{view.du, view.dv, view.dir, subdivisions, rays, with_k};
  if (built_ && *built_ == key) return false;
  built_.reset();  // a failure part-way must not leave the key of the old tables behind
  subdivisions_ = subdivisions;
  hexagon_ = TemplateHexagon(view);
  rays_.clear();
  k_.clear();
  const HexagonBounds& h = hexagon_;
  // Precomputed rays: cell centres of a rays×rays grid over the hexagon's rectangle (Fig. 2b).
  const double step_a = (h.a_max - h.a_min) / rays, step_b = (h.b_max - h.b_min) / rays;
  grid_.assign(static_cast<std::size_t>(rays) * rays, -1);
  std::vector<std::int32_t>& grid = grid_;
  for (int rb = 0; rb < rays; ++rb)
    for (int ra = 0; ra < rays; ++ra) {
      const double ea = h.a_min + (ra + 0.5) * step_a, eb = h.b_min + (rb + 0.5) * step_b;
      double q[3], s0, s1;
      for (int i = 0; i < 3; ++i) q[i] = ea * view.du[i] + eb * view.dv[i];
      if (!CubeInterval(q, view.dir.data(), &s0, &s1)) continue;
      Ray r;
      r.s0 = s0;
      r.s1 = s1;
      for (int i = 0; i < 3; ++i) {
        r.segment.entry[i] = static_cast<T>(q[i] + s0 * view.dir[i]);
        r.segment.delta[i] = static_cast<T>((s1 - s0) * view.dir[i]);
      }
      grid[static_cast<std::size_t>(rb) * rays + ra] = static_cast<std::int32_t>(rays_.size());
      rays_.push_back(r);
    }
  if (with_k) {
    k_.resize(rays_.size() * kKTableSize);
    for (std::size_t r = 0; r < rays_.size(); ++r) RayKTable(rays_[r].segment, &k_[r * kKTableSize]);
  }

  // Nearest precomputed ray that crosses the cube, for a pixel at offset (ea, eb).
  auto nearest = [&](double ea, double eb) -> std::int32_t {
    const int ra = static_cast<int>(std::floor((ea - h.a_min) / step_a));
    const int rb = static_cast<int>(std::floor((eb - h.b_min) / step_b));
    std::int32_t best = -1;
    double best_d = 1e300;
    for (int radius = 0; radius <= rays && best < 0; ++radius) {
      for (int y = rb - radius; y <= rb + radius; ++y)
        for (int x = ra - radius; x <= ra + radius; ++x) {
          if (x < 0 || y < 0 || x >= rays || y >= rays) continue;
          const std::int32_t id = grid[static_cast<std::size_t>(y) * rays + x];
          if (id < 0) continue;
          const double ca = h.a_min + (x + 0.5) * step_a - ea, cb = h.b_min + (y + 0.5) * step_b - eb;
          const double dd = ca * ca + cb * cb;
          if (dd < best_d) best_d = dd, best = id;
        }
    }
    return best;
  };

  // Pixel lists (Fig. 2a): for the sub-position (qa, qb) the centre's projection sits at
  // floor + ((qa+½)/S, (qb+½)/S); pixel (da, db) has offset (da - fa, db - fb) from it.
  // A pixel enters the list when its ray crosses the cube for some centre inside the
  // sub-position's cell: the cube is dilated by the index-space shift of half a cell. Testing
  // only the cell's centre would leave cracks where two neighbouring cubes' quantization errors
  // point apart (rows of missed pixels along hexagon edges); dilated lists overlap instead, and
  // the first hit still wins.
  double dilated[3];
  for (int i = 0; i < 3; ++i) dilated[i] = 0.5 + 0.5 * (std::fabs(view.du[i]) + std::fabs(view.dv[i])) / subdivisions;
  list_start_.resize(static_cast<std::size_t>(subdivisions) * (subdivisions + 1));
  rows_.resize(static_cast<std::size_t>(subdivisions));
  const int da_lo = static_cast<int>(std::floor(h.a_min)), da_hi = static_cast<int>(std::ceil(h.a_max)) + 1;
  const int db_lo = static_cast<int>(std::floor(h.b_min)), db_hi = static_cast<int>(std::ceil(h.b_max)) + 1;
  // Each row is gathered in a vector of its own and copied into the table at its exact size: a
  // row grown by push_back would keep up to twice the entries it holds, and the tables are the
  // largest thing a quantized frame allocates (EstimateFrameMemory counts the entries, plus one
  // row being gathered per thread).
  auto build_row = [&](int qb) {
    std::vector<PixelEntry> row;
    std::uint32_t* start = &list_start_[static_cast<std::size_t>(qb) * (subdivisions + 1)];
    for (int qa = 0; qa < subdivisions; ++qa) {
      start[qa] = static_cast<std::uint32_t>(row.size());
      const double fa = (qa + 0.5) / subdivisions, fb = (qb + 0.5) / subdivisions;
      for (int db = db_lo; db <= db_hi; ++db)
        for (int da = da_lo; da <= da_hi; ++da) {
          const double ea = da - fa, eb = db - fb;
          double q[3], s0, s1;
          for (int i = 0; i < 3; ++i) q[i] = ea * view.du[i] + eb * view.dv[i];
          if (!BoxInterval(q, view.dir.data(), dilated, &s0, &s1)) continue;
          const std::int32_t r = nearest(ea, eb);
          if (r >= 0) row.push_back({da, db, r});
        }
    }
    start[subdivisions] = static_cast<std::uint32_t>(row.size());
    std::vector<PixelEntry>& table = rows_[static_cast<std::size_t>(qb)];
    if (table.capacity() > 2 * row.size() + 64) std::vector<PixelEntry>().swap(table);  // a much smaller view now
    table.assign(row.begin(), row.end());
  };
  if (parallel_rows) {
    parallel_rows(subdivisions, build_row);
  } else {
    for (int qb = 0; qb < subdivisions; ++qb) build_row(qb);
  }
  built_ = key;
  return true;
}

template <typename T>
std::size_t QuantizedRays<T>::bytes() const {
  std::size_t entries = 0;
  for (const auto& row : rows_) entries += row.size();
  return rays_.size() * sizeof(Ray) + k_.size() * sizeof(T) + entries * sizeof(PixelEntry) +
         list_start_.size() * sizeof(std::uint32_t);
}

template class QuantizedRays<float>;
template class QuantizedRays<double>;

}  // namespace pcube
