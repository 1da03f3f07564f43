#include "rotorsweep/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "plot_frame.hpp"
#include "rotorsweep/colormap.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/models.hpp"

namespace rotorsweep {

using namespace detail;

namespace {

// A coordinate's name and unit in the run's model.
std::string coord_name(const bifurcation_result& r, plot_coord c) {
  const auto& m = model_of(r.samples.front());
  if (!m.plain() || c == plot_coord::r) return to_string(c);
  return m.state[static_cast<int>(c)].name;
}

std::string coord_units(const bifurcation_result& r, plot_coord c) {
  const auto& m = model_of(r.samples.front());
  if (!m.plain()) return coord_unit(c);
  return m.state[c == plot_coord::r ? 0 : static_cast<int>(c)].unit;
}

}  // namespace

plot_coord parse_plot_coord(std::string_view t, int model) {
  const auto& m = model_of(model);
  if (t.empty()) return m.plain() ? plot_coord::x : plot_coord::y;  // the first component; the rotor's y
  if (m.plain()) {
    for (int c = 0; c < m.dim; ++c)
      if (t == m.state[c].name) return static_cast<plot_coord>(c);
    if (t == "r" && m.dim >= 2) return plot_coord::r;
    std::string known;
    for (const auto& c : m.state) known += std::string(c.name) + ", ";
    throw input_error("unknown " + field("plot") + " coordinate '" + std::string(t) + "' of model " + m.name +
                      " (known: " + known + "r)");
  }
  if (t == "x") return plot_coord::x;
  if (t == "y") return plot_coord::y;
  if (t == "vx") return plot_coord::vx;
  if (t == "vy") return plot_coord::vy;
  if (t == "r") return plot_coord::r;
  throw input_error("unknown " + field("plot") + " coordinate '" + std::string(t) +
                    "' (known: x, y, vx, vy, r)");
}

std::string to_string(plot_coord c) {
  switch (c) {
    case plot_coord::x:
      return "x";
    case plot_coord::y:
      return "y";
    case plot_coord::vx:
      return "vx";
    case plot_coord::vy:
      return "vy";
    case plot_coord::r:
      return "r";
  }
  return "?";
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) return {lo};
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  // Ticks by index, never by repeated addition: across a range of a few ulps `v += step`
  // does not move v. A range too narrow for its magnitude (ticks that would round onto each
  // other) gets its two ends.
  const double first = std::ceil(lo / step), last = std::floor(hi / step + 1e-9);
  if (!(last - first < 1000) || (first + 1) * step == first * step) return {lo, hi};
  std::vector<double> t;
  for (double i = first; i <= last; i += 1) {
    const double v = i * step;
    t.push_back(std::fabs(v) < step * 1e-9 ? 0.0 : v);
  }
  return t;
}

rgb_image curve_image(const std::vector<double>& x, const std::vector<double>& y, int starts,
                      const std::string& x_name, const std::string& y_name, const std::string& title,
                      bool zero_line) {
  const int W = 1200, H = 720;
  rgb_image img(W, H, rgb{255, 255, 255});
  const auto [xlo, xhi] = axis_range(x);
  extent ye;
  for (double v : y) ye.add(v);
  auto [ylo, yhi] = display_range(ye);
  if (zero_line) ylo = std::min(ylo, 0.0), yhi = std::max(yhi, 0.0);
  const frame f{110, W - 30, 46, H - 110, xlo, xhi, ylo, yhi};
  draw_grid(img, f);
  if (zero_line) {
    for (int px = f.left; px <= f.right; px += 8)
      img.hline(px, std::min(px + 4, f.right), f.py(0.0), rgb{200, 30, 30});
  }
  const rgb ink{20, 70, 200};
  int prev_x = -1, prev_y = -1;
  std::size_t finite = 0, nan = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (int k = 0; k < starts; ++k) {
      const double v = y[i * starts + k];
      if (!std::isfinite(v)) {
        ++nan;
        if (k == 0) prev_x = -1;
        continue;
      }
      ++finite;
      const int px = f.px(x[i]), py = f.py(v);
      img.fill_rect(px - 1, py - 1, px + 1, py + 1, ink);
      if (k == 0) {
        if (prev_x >= 0) {  // join consecutive samples of start 0
          const int steps = std::max(std::abs(px - prev_x), std::abs(py - prev_y));
          for (int t = 0; t <= steps; ++t)
            img.set(prev_x + (px - prev_x) * t / std::max(steps, 1),
                    prev_y + (py - prev_y) * t / std::max(steps, 1), ink);
        }
        prev_x = px;
        prev_y = py;
      }
    }
  draw_axes(img, f, x_name, y_name, title);
  const int ly = H - 44;
  img.fill_rect(0, ly - 6, W - 1, H - 1, rgb{245, 245, 245});
  img.hline(0, W - 1, ly - 6, grey);
  const std::string l1 = x_name + ": " + label(x.front()) + " .. " + label(x.back()) + " (" +
                         std::to_string(x.size()) + " samples x " + std::to_string(starts) + " starts)    " +
                         y_name + ": " +
                         (finite ? label(ye.lo) + " .. " + label(ye.hi) : std::string("none finite")) +
                         (nan ? "    " + std::to_string(nan) + " flagged/NaN" : "");
  img.text(12, ly + 6, l1, black, 2);
  return img;
}

rgb_image bifurcation_image(const bifurcation_result& r, const std::string& axis_name, plot_coord coord,
                            const std::string& title) {
  const int W = 1200, H = 780;
  const int left = 110, right = W - 30, top = 46, bottom = H - 130;
  const int pw = right - left + 1, ph = bottom - top + 1;
  rgb_image img(W, H, rgb{255, 255, 255});

  const std::size_t per_sample = static_cast<std::size_t>(r.starts) * r.sections;
  extent ve;
  for (std::size_t i = 0; i < std::size_t(r.count) * per_sample; ++i)
    ve.add(coord_value(&r.sections_data[i * 4], coord));
  const auto [ylo, yhi] = display_range(ve);
  const auto [xlo, xhi] = axis_range(r.axis_values);
  const std::size_t finite = ve.finite;

  // Density: count points per pixel, shade by log(1 + count).
  std::vector<std::uint32_t> cnt(std::size_t(pw) * ph, 0);
  // With fewer samples than pixel columns each sample fills the columns nearest to it, so
  // the diagram has no empty stripes between samples.
  const double cell = r.count > 1 ? double(pw - 1) / double(r.count - 1) : 1.0;
  for (std::int64_t i = 0; i < r.count; ++i) {
    const double pos = (r.axis_values[i] - xlo) / (xhi - xlo) * (pw - 1);
    int c0 = static_cast<int>(std::lround(pos)), c1 = c0;
    if (cell > 1.0) {
      c0 = std::max(0, static_cast<int>(std::ceil(pos - 0.5 * cell)));
      c1 = std::min(pw - 1, std::max(c0, static_cast<int>(std::ceil(pos + 0.5 * cell)) - 1));
    }
    for (std::size_t k = 0; k < per_sample; ++k) {
      const double v = coord_value(&r.sections_data[(i * per_sample + k) * 4], coord);
      if (!std::isfinite(v)) continue;
      const int py = static_cast<int>(std::lround((yhi - v) / (yhi - ylo) * (ph - 1)));
      if (py < 0 || py >= ph) continue;
      for (int px = std::max(c0, 0); px <= std::min(c1, pw - 1); ++px) ++cnt[std::size_t(py) * pw + px];
    }
  }
  const std::uint32_t cmax = std::max<std::uint32_t>(1, *std::max_element(cnt.begin(), cnt.end()));
  const double lmax = std::log1p(double(cmax));

  draw_grid(img, {left, right, top, bottom, xlo, xhi, ylo, yhi});

  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < pw; ++x) {
      const auto c = cnt[std::size_t(y) * pw + x];
      if (!c) continue;
      // Single points stay visible (mid blue); dense pixels go to near black.
      const double s = 0.35 + 0.65 * std::log1p(double(c)) / lmax;
      img.set(left + x, top + y,
              rgb{std::uint8_t(std::lround(30 * (1 - s))), std::uint8_t(std::lround(90 * (1 - s))),
                  std::uint8_t(std::lround(200 * (1 - s) + 40 * (1 - s)))});
    }

  draw_axes(img, {left, right, top, bottom, xlo, xhi, ylo, yhi}, axis_name,
            coord_name(r, coord) + " [" + coord_units(r, coord) + "] at " +
                (model_of(r.samples.front()).plain() ? "the sections" : "phase 2 pi"),
            title);

  // Legend strip with the ranges and the density scale.
  const int ly = H - 66;
  img.fill_rect(0, ly - 6, W - 1, H - 1, rgb{245, 245, 245});
  img.hline(0, W - 1, ly - 6, grey);
  const std::string l1 = axis_name + ": " + label(r.axis_values.front()) + " .. " +
                         label(r.axis_values.back()) + " (" + std::to_string(r.count) + " samples)    " +
                         to_string(coord) + ": " + label(ve.finite ? ve.lo : -1) + " .. " +
                         label(ve.finite ? ve.hi : 1) + " " + coord_units(r, coord);
  img.text(12, ly + 4, l1, black, 2);
  const std::string l2 = std::to_string(finite) + " points (" + std::to_string(r.count) + " x " +
                         std::to_string(r.starts) + " starts x " + std::to_string(r.sections) +
                         " sections), shade = log density, max " + std::to_string(cmax) + " per pixel";
  img.text(12, ly + 30, l2, grey, 1);
  img.text(W - 30 - 160 - rgb_image::text_width("sparse", 1) - 6, ly + 30, "sparse", grey, 1);
  img.text(W - 30 + 6 - 30, ly + 44, "dense", grey, 1);
  const int bx = W - 30 - 160;
  for (int i = 0; i < 160; ++i) {
    const double s = 0.35 + 0.65 * i / 159.0;
    img.vline(bx + i, ly + 28, ly + 40,
              rgb{std::uint8_t(std::lround(30 * (1 - s))), std::uint8_t(std::lround(90 * (1 - s))),
                  std::uint8_t(std::lround(240 * (1 - s)))});
  }
  return img;
}

}  // namespace rotorsweep
