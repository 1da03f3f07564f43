// The map images: a raster of per-pixel values with a colour bar or a category legend.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "plot_frame.hpp"
#include "rotorsweep/colormap.hpp"
#include "rotorsweep/plot.hpp"

namespace rotorsweep {

using namespace detail;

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

namespace {

// The colour scale of a map: the finite range, log or linear, centred on 0 when diverging.
struct colour_scale {
  extent e;
  std::size_t nan = 0;
  double lo = 0, hi = 1;
  bool log = false;
  double unit(double v) const {  // position on the colour bar, 0..1
    if (log) return (std::log10(std::max(v, lo)) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
    return (v - lo) / (hi - lo);
  }
};

bool bad_pixel(const map_image_spec& m, std::size_t i) {
  return (!m.flagged.empty() && m.flagged[i]) || !std::isfinite(m.values[i]);
}

colour_scale scale_of(const map_image_spec& m) {
  colour_scale c;
  double pos_lo = INFINITY;
  for (std::size_t i = 0; i < m.values.size(); ++i) {
    if (bad_pixel(m, i)) {
      ++c.nan;
      continue;
    }
    c.e.add(m.values[i]);
    if (m.values[i] > 0) pos_lo = std::min(pos_lo, m.values[i]);
  }
  c.lo = c.e.finite ? c.e.lo : 0, c.hi = c.e.finite ? c.e.hi : 1;
  c.log = m.scale == map_scale::log && std::isfinite(pos_lo) && c.e.hi > pos_lo;
  if (m.scale == map_scale::diverging) {
    const double a = std::max({std::fabs(c.lo), std::fabs(c.hi), 1e-300});
    c.lo = -a, c.hi = a;
  } else if (c.log) {
    c.lo = pos_lo;
  } else if (!(c.hi > c.lo)) {
    const double pad = std::max(std::fabs(c.lo) * 1e-6, 1e-12);
    c.lo -= pad, c.hi += pad;
  }
  return c;
}

// The categories present (value 0 is "none", the rest by value) and whether 0 is.
std::vector<int> categories_of(const map_image_spec& m, bool& zero_present) {
  std::vector<char> seen;
  zero_present = false;
  for (std::size_t i = 0; i < m.values.size(); ++i) {
    if (bad_pixel(m, i)) continue;
    const int c = static_cast<int>(std::lround(m.values[i]));
    if (c == 0) {
      zero_present = true;
      continue;
    }
    if (c > 0 && std::size_t(c) >= seen.size()) seen.resize(std::size_t(c) + 1, 0);
    if (c > 0) seen[std::size_t(c)] = 1;
  }
  std::vector<int> present;
  for (std::size_t c = 1; c < seen.size(); ++c)
    if (seen[c]) present.push_back(static_cast<int>(c));
  return present;
}

void draw_colour_bar(rgb_image& img, const map_image_spec& m, const colour_scale& cs, int bx, int top, int ph,
                     int bar_w, int legend_w) {
  for (int py = 0; py < ph; ++py) {
    const double u = 1.0 - (py + 0.5) / ph;
    img.hline(bx, bx + bar_w - 1, top + py,
              m.scale == map_scale::diverging ? cool_warm(2 * u - 1) : viridis(u));
  }
  img.hline(bx - 1, bx + bar_w, top - 1, black);
  img.hline(bx - 1, bx + bar_w, top + ph, black);
  img.vline(bx - 1, top - 1, top + ph, black);
  img.vline(bx + bar_w, top - 1, top + ph, black);
  std::vector<double> ticks;
  if (cs.log) {
    for (double d = std::ceil(std::log10(cs.lo)); d <= std::floor(std::log10(cs.hi)) + 1e-9; d += 1)
      ticks.push_back(std::pow(10.0, d));
    if (ticks.size() < 2) ticks = {cs.lo, cs.hi};
  } else {
    ticks = nice_ticks(cs.lo, cs.hi, 6);
  }
  const double step = cs.log ? 0 : tick_step(ticks);
  for (double v : ticks) {
    const double u = cs.unit(v);
    if (!(u >= -1e-9 && u <= 1 + 1e-9)) continue;
    const int y = top + static_cast<int>(std::lround((1.0 - u) * (ph - 1)));
    img.hline(bx + bar_w, bx + bar_w + 4, y, black);
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    img.text(bx + bar_w + 8, y - 3, cs.log ? std::string(buf) : tick_label(v, step), black, 1);
  }
  img.text_vertical(bx + bar_w + legend_w - 22, top + ph / 2 + rgb_image::text_width(m.value_label, 2) / 2,
                    m.value_label, black, 2);
}

void draw_category_legend(rgb_image& img, const map_image_spec& m, const std::vector<int>& present,
                          bool zero_present, int bx, int top, int ph) {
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

// The legend strip under the plot: ranges, the scale, what magenta means.
void draw_range_strip(rgb_image& img, const map_image_spec& m, const colour_scale& cs,
                      std::size_t categories) {
  const int W = img.width(), H = img.height();
  const int ly = H - 44;
  img.fill_rect(0, ly - 6, W - 1, H - 1, rgb{245, 245, 245});
  img.hline(0, W - 1, ly - 6, grey);
  std::string l1 = m.x_label + ": " + format_number(m.x.from) + " .. " + format_number(m.x.to) + " (" +
                   std::to_string(m.x.count) + ")   " + m.y_label + ": " + format_number(m.y.from) + " .. " +
                   format_number(m.y.to) + " (" + std::to_string(m.y.count) + ")";
  std::string l2;
  if (m.scale != map_scale::categorical)
    l2 = std::string(m.scale == map_scale::diverging ? "diverging, 0 at the centre, "
                     : cs.log                        ? "log scale, "
                                                     : "") +
         "range " + (cs.e.finite ? label(cs.e.lo) + " .. " + label(cs.e.hi) : std::string("none finite")) +
         (cs.log && cs.e.lo <= 0 ? " (values <= " + label(cs.lo) + " at the bottom)" : "");
  else
    l2 = std::to_string(categories) + " categories";
  l2 += "    " + std::to_string(cs.nan) + " NaN/flagged pixels (magenta)";
  const int lscale = rgb_image::text_width(l1, 2) < W - 24 ? 2 : 1;
  img.text(12, ly + 2, l1, black, lscale);
  img.text(12, ly + 26, l2, grey, 1);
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
  const colour_scale cs = scale_of(m);
  bool zero_present = false;
  const std::vector<int> present = categorical ? categories_of(m, zero_present) : std::vector<int>{};
  auto colour_of = [&](std::size_t i) -> rgb {
    if (bad_pixel(m, i)) return nan_colour;
    const double v = m.values[i];
    switch (m.scale) {
      case map_scale::categorical: {
        const int c = static_cast<int>(std::lround(v));
        return c == 0 ? m.zero_colour : category_colour(c);
      }
      case map_scale::diverging:
        return cool_warm(v / cs.hi);
      default:
        return viridis(cs.unit(v));
    }
  };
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
  if (!categorical)
    draw_colour_bar(img, m, cs, bx, top, ph, bar_w, legend_w);
  else
    draw_category_legend(img, m, present, zero_present, bx, top, ph);
  draw_range_strip(img, m, cs, present.size());
  return img;
}

}  // namespace rotorsweep
