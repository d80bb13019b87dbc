#pragma once
// Piecewise-constant distribution over the cells of an nx x ny grid (row-major weights >= 0):
// a marginal Distribution1D over the rows (by each row's total) and one conditional
// Distribution1D per row (docs/DESIGN.md §2.6). The environment light (scene/environment.h)
// samples its texels with it, each weighted by luminance times the texel's solid angle.
#include <cmath>  // before distribution.h, which uses std::nextafter without including it

#include "metrolux/math/distribution.h"

#include <cstdint>
#include <vector>

namespace metrolux {

class Distribution2D {
 public:
  struct Sample {
    int x = 0, y = 0;       // the cell (column, row)
    double fx = 0, fy = 0;  // where in the cell, each in [0,1) (the numbers rescaled)
    double pmf = 0;         // the cell's probability
  };

  Distribution2D() = default;
  // weights[y * nx + x]; negative or NaN weights count as 0. nx, ny >= 1 and weights.size() == nx * ny.
  Distribution2D(int nx, int ny, const std::vector<double>& weights) { build(nx, ny, weights); }

  void build(int nx, int ny, const std::vector<double>& weights) {
    nx_ = nx;
    ny_ = ny;
    rows_.assign(static_cast<size_t>(ny), Distribution1D{});
    std::vector<double> row_total(static_cast<size_t>(ny), 0.0), row(static_cast<size_t>(nx));
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        const double w = weights[static_cast<size_t>(y) * nx + x];
        row[static_cast<size_t>(x)] = w > 0 && std::isfinite(w) ? w : 0.0;
      }
      rows_[static_cast<size_t>(y)].build(row);
      row_total[static_cast<size_t>(y)] = rows_[static_cast<size_t>(y)].total();
    }
    marginal_.build(row_total);
  }

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  bool empty() const { return marginal_.empty(); }
  double total() const { return marginal_.total(); }  // sum of the weights

  // The cell of (u1 -> row by the marginal, u2 -> column by that row's conditional), u in
  // [0,1), with the numbers rescaled into the cell. Must not be called when empty().
  Sample sample(double u1, double u2) const {
    Sample s;
    s.y = static_cast<int>(marginal_.sample(u1, &s.fy));
    const Distribution1D& row = rows_[static_cast<size_t>(s.y)];
    s.x = static_cast<int>(row.sample(u2, &s.fx));
    s.pmf = marginal_.pmf(static_cast<size_t>(s.y)) * row.pmf(static_cast<size_t>(s.x));
    return s;
  }

  // Probability of cell (x, y): 0 outside the grid, for a zero-weight cell, or when empty().
  double pmf(int x, int y) const {
    if (empty() || x < 0 || y < 0 || x >= nx_ || y >= ny_) return 0.0;
    const Distribution1D& row = rows_[static_cast<size_t>(y)];
    if (row.empty()) return 0.0;
    return marginal_.pmf(static_cast<size_t>(y)) * row.pmf(static_cast<size_t>(x));
  }

 private:
  int nx_ = 0, ny_ = 0;
  Distribution1D marginal_;
  std::vector<Distribution1D> rows_;
};

}  // namespace metrolux
