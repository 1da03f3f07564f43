// What the diagrams and the maps share: tick labels, the plot frame with its axes, value
// extents. Internal to the drivers' plots.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "rotorsweep/colormap.hpp"
#include "rotorsweep/image.hpp"
#include "rotorsweep/params.hpp"
#include "rotorsweep/plot.hpp"

namespace rotorsweep::detail {

inline std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A tick label with enough digits to tell ticks `step` apart (0.01000002 next to 0.01000004).
inline std::string tick_label(double v, double step) {
  int digits = 6;
  if (step > 0 && std::isfinite(step) && v != 0)
    digits = std::clamp(static_cast<int>(std::ceil(std::log10(std::fabs(v) / step))) + 1, 3, 15);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

inline double tick_step(const std::vector<double>& t) { return t.size() > 1 ? t[1] - t[0] : 0.0; }

inline double coord_value(const double* s, plot_coord c) {
  switch (c) {
    case plot_coord::x:
      return s[0];
    case plot_coord::y:
      return s[1];
    case plot_coord::vx:
      return s[2];
    case plot_coord::vy:
      return s[3];
    case plot_coord::r:
      return std::sqrt(s[0] * s[0] + s[1] * s[1]);
  }
  return 0;
}

inline const char* coord_unit(plot_coord c) {
  return (c == plot_coord::vx || c == plot_coord::vy) ? "m/s" : "m";
}

struct frame {
  int left, right, top, bottom;
  double xlo, xhi, ylo, yhi;
  int px(double v) const { return left + int(std::lround((v - xlo) / (xhi - xlo) * (right - left))); }
  int py(double v) const { return top + int(std::lround((yhi - v) / (yhi - ylo) * (bottom - top))); }
};

inline const rgb black{0, 0, 0}, grey{120, 120, 120}, light{232, 232, 232};

inline void draw_grid(rgb_image& img, const frame& f) {
  for (double v : nice_ticks(f.xlo, f.xhi, 8)) img.vline(f.px(v), f.top, f.bottom, light);
  for (double v : nice_ticks(f.ylo, f.yhi, 6)) img.hline(f.left, f.right, f.py(v), light);
}

// Frame, ticks with labels, axis names and title.
inline void draw_axes(rgb_image& img, const frame& f, const std::string& x_name, const std::string& y_name,
                      const std::string& title) {
  img.hline(f.left - 1, f.right + 1, f.top - 1, black);
  img.hline(f.left - 1, f.right + 1, f.bottom + 1, black);
  img.vline(f.left - 1, f.top - 1, f.bottom + 1, black);
  img.vline(f.right + 1, f.top - 1, f.bottom + 1, black);
  // x labels at double size unless they would crowd: then fewer ticks, then single size.
  std::vector<double> xt;
  int xscale = 2;
  for (int target : {8, 5, 3, 2}) {
    xt = nice_ticks(f.xlo, f.xhi, target);
    int width = 0;
    for (double v : xt) width += rgb_image::text_width(tick_label(v, tick_step(xt)), 2) + 12;
    if (width <= f.right - f.left) break;
    if (target == 2) xscale = 1;
  }
  const auto yt = nice_ticks(f.ylo, f.yhi, 6);
  for (double v : xt) {
    const int x = f.px(v);
    img.vline(x, f.bottom + 1, f.bottom + 6, black);
    const auto s = tick_label(v, tick_step(xt));
    img.text(x - rgb_image::text_width(s, xscale) / 2, f.bottom + 12, s, black, xscale);
  }
  for (double v : yt) {
    const int y = f.py(v);
    img.hline(f.left - 6, f.left - 1, y, black);
    const auto s = tick_label(v, tick_step(yt));
    img.text(f.left - 10 - rgb_image::text_width(s, 1), y - 3, s, black, 1);
  }
  img.text((f.left + f.right) / 2 - rgb_image::text_width(x_name, 2) / 2, f.bottom + 38, x_name, black, 2);
  img.text_vertical(14, (f.top + f.bottom) / 2 + rgb_image::text_width(y_name, 2) / 2, y_name, black, 2);
  // Large above the plot if it fits there, else large from the image's left edge, else small.
  const int large = rgb_image::text_width(title, 2);
  const int tx = f.left + large < img.width() - 8 ? f.left : 8;
  const int tscale = tx + large < img.width() - 8 ? 2 : 1;
  img.text(tscale == 2 ? tx : f.left, 14, title, black, tscale);
}

// Finite values seen: their extent and count.
struct extent {
  double lo = INFINITY, hi = -INFINITY;
  std::size_t finite = 0;
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    ++finite;
  }
};

// The plotted range: the extent (or -1..1 with nothing finite), widened if it is a point,
// padded by 4 %.
// A range narrower than its labels can show (a converged orbit, a sweep a few ulps wide)
// is drawn as a small band around its middle.
inline std::pair<double, double> widened(double lo, double hi, double pad) {
  if (hi - lo > 1e-9 * std::max(std::fabs(lo), std::fabs(hi))) return {lo, hi};
  const double mid = lo + (hi - lo) / 2;
  return {mid - pad, mid + pad};
}

inline std::pair<double, double> display_range(const extent& e) {
  double lo = e.finite ? e.lo : -1, hi = e.finite ? e.hi : 1;
  std::tie(lo, hi) = widened(lo, hi, std::max(std::fabs(lo) * 1e-6, 1e-12));
  const double p = 0.04 * (hi - lo);
  return {lo - p, hi + p};
}

// The swept axis, ascending, never empty.
inline std::pair<double, double> axis_range(const std::vector<double>& x) {
  double lo = x.front(), hi = x.back();
  if (lo > hi) std::swap(lo, hi);
  return widened(lo, hi, hi == lo ? 0.5 : std::fabs(lo) * 1e-6);
}

}  // namespace rotorsweep::detail
