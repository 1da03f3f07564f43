#include "rotorsweep/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rotorsweep/colormap.hpp"
#include "rotorsweep/error.hpp"

namespace rotorsweep {

plot_coord parse_plot_coord(std::string_view t) {
  if (t == "x") return plot_coord::x;
  if (t == "y") return plot_coord::y;
  if (t == "vx") return plot_coord::vx;
  if (t == "vy") return plot_coord::vy;
  if (t == "r") return plot_coord::r;
  throw input_error("unknown --plot coordinate '" + std::string(t) + "' (known: x, y, vx, vy, r)");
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
  std::vector<double> t;
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double v = std::ceil(lo / step) * step; v <= hi + step * 1e-9; v += step)
    t.push_back(std::fabs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

namespace {

std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A tick label with enough digits to tell ticks `step` apart (0.01000002 next to 0.01000004).
std::string tick_label(double v, double step) {
  int digits = 6;
  if (step > 0 && std::isfinite(step) && v != 0)
    digits = std::clamp(static_cast<int>(std::ceil(std::log10(std::fabs(v) / step))) + 1, 3, 15);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

double tick_step(const std::vector<double>& t) { return t.size() > 1 ? t[1] - t[0] : 0.0; }

double coord_value(const double* s, plot_coord c) {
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

const char* coord_unit(plot_coord c) { return (c == plot_coord::vx || c == plot_coord::vy) ? "m/s" : "m"; }

struct frame {
  int left, right, top, bottom;
  double xlo, xhi, ylo, yhi;
  int px(double v) const { return left + int(std::lround((v - xlo) / (xhi - xlo) * (right - left))); }
  int py(double v) const { return top + int(std::lround((yhi - v) / (yhi - ylo) * (bottom - top))); }
};

const rgb black{0, 0, 0}, grey{120, 120, 120}, light{232, 232, 232};

void draw_grid(rgb_image& img, const frame& f) {
  for (double v : nice_ticks(f.xlo, f.xhi, 8)) img.vline(f.px(v), f.top, f.bottom, light);
  for (double v : nice_ticks(f.ylo, f.yhi, 6)) img.hline(f.left, f.right, f.py(v), light);
}

// Frame, ticks with labels, axis names and title.
void draw_axes(rgb_image& img, const frame& f, const std::string& x_name, const std::string& y_name,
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
std::pair<double, double> display_range(const extent& e) {
  double lo = e.finite ? e.lo : -1, hi = e.finite ? e.hi : 1;
  if (!(hi > lo)) {
    const double pad = std::max(std::fabs(lo) * 1e-6, 1e-12);
    lo -= pad;
    hi += pad;
  }
  const double p = 0.04 * (hi - lo);
  return {lo - p, hi + p};
}

// The swept axis, ascending, never empty.
std::pair<double, double> axis_range(const std::vector<double>& x) {
  double lo = x.front(), hi = x.back();
  if (lo > hi) std::swap(lo, hi);
  if (!(hi > lo)) lo -= 0.5, hi += 0.5;
  return {lo, hi};
}

}  // namespace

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
            to_string(coord) + " [" + coord_unit(coord) + "] at phase 2 pi", title);

  // Legend strip with the ranges and the density scale.
  const int ly = H - 66;
  img.fill_rect(0, ly - 6, W - 1, H - 1, rgb{245, 245, 245});
  img.hline(0, W - 1, ly - 6, grey);
  const std::string l1 = axis_name + ": " + label(r.axis_values.front()) + " .. " +
                         label(r.axis_values.back()) + " (" + std::to_string(r.count) + " samples)    " +
                         to_string(coord) + ": " + label(ve.finite ? ve.lo : -1) + " .. " +
                         label(ve.finite ? ve.hi : 1) + " " + coord_unit(coord);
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

namespace {

// Plot size for n cells: whole blocks of at least ~600 px for small grids, one pixel per cell
// up to 1024, nearest-neighbour sampled beyond.
int plot_size(std::int64_t n) {
  if (n >= 600) return static_cast<int>(std::min<std::int64_t>(n, 1024));
  return static_cast<int>(n * std::max<std::int64_t>(1, 600 / n));
}

// The plotted value range [lo, hi] of the axis, cells centred on their values.
std::pair<double, double> cell_range(const axis_spec& a) {
  double lo = std::min(a.from, a.to), hi = std::max(a.from, a.to);
  if (a.count > 1) {
    const double half = 0.5 * (hi - lo) / double(a.count - 1);
    return {lo - half, hi + half};
  }
  const double pad = std::max(std::fabs(lo) * 1e-3, 1e-12);
  return {lo - pad, hi + pad};
}

// Index of the cell whose value is nearest v.
std::int64_t cell_of(const axis_spec& a, double v) {
  if (a.count == 1 || a.to == a.from) return 0;
  const double u = (v - a.from) / (a.to - a.from) * double(a.count - 1);
  return std::clamp<std::int64_t>(std::llround(u), 0, a.count - 1);
}

}  // namespace

rgb_image map_image(const map_image_spec& m) {
  const int pw = plot_size(m.x.count), ph = plot_size(m.y.count);
  const bool categorical = m.scale == map_scale::categorical;
  const int left = 120, top = 46, bar_gap = 28, bar_w = 26;
  const int legend_w = categorical ? 200 : 150;
  const int W = left + pw + bar_gap + bar_w + legend_w, H = top + ph + 116;
  rgb_image img(W, H, rgb{255, 255, 255});
  const auto [xlo, xhi] = cell_range(m.x);
  const auto [ylo, yhi] = cell_range(m.y);
  const frame f{left, left + pw - 1, top, top + ph - 1, xlo, xhi, ylo, yhi};
  const std::size_t n = static_cast<std::size_t>(m.x.count * m.y.count);
  auto bad = [&](std::size_t i) {
    return (!m.flagged.empty() && m.flagged[i]) || !std::isfinite(m.values[i]);
  };

  // The colour scale.
  extent e;
  std::size_t nan = 0;
  double pos_lo = INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    if (bad(i)) {
      ++nan;
      continue;
    }
    e.add(m.values[i]);
    if (m.values[i] > 0) pos_lo = std::min(pos_lo, m.values[i]);
  }
  double lo = e.finite ? e.lo : 0, hi = e.finite ? e.hi : 1;
  const bool log = m.scale == map_scale::log && std::isfinite(pos_lo) && e.hi > pos_lo;
  if (m.scale == map_scale::diverging) {
    const double a = std::max({std::fabs(lo), std::fabs(hi), 1e-300});
    lo = -a, hi = a;
  } else if (log) {
    lo = pos_lo;
  } else if (!(hi > lo)) {
    const double pad = std::max(std::fabs(lo) * 1e-6, 1e-12);
    lo -= pad, hi += pad;
  }
  auto unit_of = [&](double v) {  // position on the colour bar, 0..1
    if (log) return (std::log10(std::max(v, lo)) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
    return (v - lo) / (hi - lo);
  };
  // Categories present (categorical maps): value 0 is "none", the rest by value.
  std::vector<int> present;
  bool zero_present = false;
  auto colour_of = [&](std::size_t i) -> rgb {
    if (bad(i)) return nan_colour;
    const double v = m.values[i];
    switch (m.scale) {
      case map_scale::categorical: {
        const int c = static_cast<int>(std::lround(v));
        return c == 0 ? m.zero_colour : category_colour(c);
      }
      case map_scale::diverging:
        return cool_warm(v / hi);
      default:
        return viridis(unit_of(v));
    }
  };
  if (categorical) {
    std::vector<char> seen;
    for (std::size_t i = 0; i < n; ++i) {
      if (bad(i)) continue;
      const int c = static_cast<int>(std::lround(m.values[i]));
      if (c == 0) {
        zero_present = true;
        continue;
      }
      if (c > 0 && std::size_t(c) >= seen.size()) seen.resize(std::size_t(c) + 1, 0);
      if (c > 0) seen[std::size_t(c)] = 1;
    }
    for (std::size_t c = 1; c < seen.size(); ++c)
      if (seen[c]) present.push_back(static_cast<int>(c));
  }

  // The raster: y grows upwards, so the top row of the plot is the last grid row.
  for (int py = 0; py < ph; ++py) {
    const double yv = yhi - (py + 0.5) / ph * (yhi - ylo);
    const std::int64_t row = cell_of(m.y, yv);
    for (int px = 0; px < pw; ++px) {
      const double xv = xlo + (px + 0.5) / pw * (xhi - xlo);
      const std::size_t i = static_cast<std::size_t>(row * m.x.count + cell_of(m.x, xv));
      img.set(left + px, top + py, colour_of(i));
    }
  }
  draw_axes(img, f, m.x_label, m.y_label, m.title);

  // Colour bar or category legend, right of the plot.
  const int bx = left + pw + bar_gap;
  if (!categorical) {
    for (int py = 0; py < ph; ++py) {
      const double u = 1.0 - (py + 0.5) / ph;
      rgb c;
      if (m.scale == map_scale::diverging)
        c = cool_warm(2 * u - 1);
      else
        c = viridis(u);
      img.hline(bx, bx + bar_w - 1, top + py, c);
    }
    img.hline(bx - 1, bx + bar_w, top - 1, black);
    img.hline(bx - 1, bx + bar_w, top + ph, black);
    img.vline(bx - 1, top - 1, top + ph, black);
    img.vline(bx + bar_w, top - 1, top + ph, black);
    std::vector<double> ticks;
    if (log) {
      for (double d = std::ceil(std::log10(lo)); d <= std::floor(std::log10(hi)) + 1e-9; d += 1)
        ticks.push_back(std::pow(10.0, d));
      if (ticks.size() < 2) ticks = {lo, hi};
    } else {
      ticks = nice_ticks(lo, hi, 6);
    }
    const double step = log ? 0 : tick_step(ticks);
    for (double v : ticks) {
      const double u = unit_of(v);
      if (!(u >= -1e-9 && u <= 1 + 1e-9)) continue;
      const int y = top + static_cast<int>(std::lround((1.0 - u) * (ph - 1)));
      img.hline(bx + bar_w, bx + bar_w + 4, y, black);
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.3g", v);
      img.text(bx + bar_w + 8, y - 3, log ? std::string(buf) : tick_label(v, step), black, 1);
    }
    img.text_vertical(bx + bar_w + legend_w - 22, top + ph / 2 + rgb_image::text_width(m.value_label, 2) / 2,
                      m.value_label, black, 2);
  } else {
    int y = top;
    img.text(bx, y, m.value_label, black, 1);
    y += 16;
    auto entry = [&](rgb c, const std::string& text) {
      if (y + 12 > top + ph) return;
      img.fill_rect(bx, y, bx + 14, y + 10, c);
      img.text(bx + 20, y + 2, text, black, 1);
      y += 15;
    };
    const std::size_t shown = std::min<std::size_t>(present.size(), std::size_t(std::max(1, (ph - 60) / 15)));
    for (std::size_t k = 0; k < shown; ++k) entry(category_colour(present[k]), std::to_string(present[k]));
    if (shown < present.size())
      entry(rgb{255, 255, 255}, "... " + std::to_string(present.size() - shown) + " more");
    if (zero_present || m.always_zero_entry) entry(m.zero_colour, m.zero_label);
  }
  // Legend strip: ranges, the scale, what magenta means.
  const int ly = H - 44;
  img.fill_rect(0, ly - 6, W - 1, H - 1, rgb{245, 245, 245});
  img.hline(0, W - 1, ly - 6, grey);
  std::string l1 = m.x_label + ": " + format_number(m.x.from) + " .. " + format_number(m.x.to) + " (" +
                   std::to_string(m.x.count) + ")   " + m.y_label + ": " + format_number(m.y.from) + " .. " +
                   format_number(m.y.to) + " (" + std::to_string(m.y.count) + ")";
  std::string l2;
  if (!categorical)
    l2 = std::string(m.scale == map_scale::diverging ? "diverging, 0 at the centre, "
                     : log                           ? "log scale, "
                                                     : "") +
         "range " + (e.finite ? label(e.lo) + " .. " + label(e.hi) : std::string("none finite")) +
         (log && e.lo <= 0 ? " (values <= " + label(lo) + " at the bottom)" : "");
  else
    l2 = std::to_string(present.size()) + " categories";
  l2 += "    " + std::to_string(nan) + " NaN/flagged pixels (magenta)";
  const int lscale = rgb_image::text_width(l1, 2) < W - 24 ? 2 : 1;
  img.text(12, ly + 2, l1, black, lscale);
  img.text(12, ly + 26, l2, grey, 1);
  return img;
}

}  // namespace rotorsweep
