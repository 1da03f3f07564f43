#include "rotorsweep/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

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
    case plot_coord::x: return "x";
    case plot_coord::y: return "y";
    case plot_coord::vx: return "vx";
    case plot_coord::vy: return "vy";
    case plot_coord::r: return "r";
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

double coord_value(const double* s, plot_coord c) {
  switch (c) {
    case plot_coord::x: return s[0];
    case plot_coord::y: return s[1];
    case plot_coord::vx: return s[2];
    case plot_coord::vy: return s[3];
    case plot_coord::r: return std::sqrt(s[0] * s[0] + s[1] * s[1]);
  }
  return 0;
}

const char* coord_unit(plot_coord c) {
  return (c == plot_coord::vx || c == plot_coord::vy) ? "m/s" : "m";
}

}  // namespace

rgb_image bifurcation_image(const bifurcation_result& r, const std::string& axis_name, plot_coord coord,
                            const std::string& title) {
  const int W = 1200, H = 780;
  const int left = 110, right = W - 30, top = 46, bottom = H - 130;
  const int pw = right - left + 1, ph = bottom - top + 1;
  const rgb white{255, 255, 255}, black{0, 0, 0}, grey{120, 120, 120}, light{232, 232, 232};
  rgb_image img(W, H, white);

  const std::size_t per_sample = static_cast<std::size_t>(r.starts) * r.sections;
  double vlo = INFINITY, vhi = -INFINITY;
  std::size_t finite = 0;
  for (std::size_t i = 0; i < std::size_t(r.count) * per_sample; ++i) {
    const double v = coord_value(&r.sections_data[i * 4], coord);
    if (!std::isfinite(v)) continue;
    vlo = std::min(vlo, v);
    vhi = std::max(vhi, v);
    ++finite;
  }
  if (finite == 0) vlo = -1, vhi = 1;
  if (!(vhi > vlo)) {
    const double pad = std::max(std::fabs(vlo) * 1e-6, 1e-12);
    vlo -= pad;
    vhi += pad;
  }
  const double vpad = 0.04 * (vhi - vlo);
  const double ylo = vlo - vpad, yhi = vhi + vpad;
  double xlo = r.axis_values.front(), xhi = r.axis_values.back();
  if (xlo > xhi) std::swap(xlo, xhi);
  if (!(xhi > xlo)) xlo -= 0.5, xhi += 0.5;

  // Density: count points per pixel, shade by log(1 + count).
  std::vector<std::uint32_t> cnt(std::size_t(pw) * ph, 0);
  for (std::int64_t i = 0; i < r.count; ++i) {
    const int px = static_cast<int>(std::lround((r.axis_values[i] - xlo) / (xhi - xlo) * (pw - 1)));
    for (std::size_t k = 0; k < per_sample; ++k) {
      const double v = coord_value(&r.sections_data[(i * per_sample + k) * 4], coord);
      if (!std::isfinite(v)) continue;
      const int py = static_cast<int>(std::lround((yhi - v) / (yhi - ylo) * (ph - 1)));
      if (px >= 0 && px < pw && py >= 0 && py < ph) ++cnt[std::size_t(py) * pw + px];
    }
  }
  const std::uint32_t cmax = std::max<std::uint32_t>(1, *std::max_element(cnt.begin(), cnt.end()));
  const double lmax = std::log1p(double(cmax));

  // Grid lines under the points.
  const auto xt = nice_ticks(xlo, xhi, 8), yt = nice_ticks(ylo, yhi, 6);
  auto to_px = [&](double v) { return left + int(std::lround((v - xlo) / (xhi - xlo) * (pw - 1))); };
  auto to_py = [&](double v) { return top + int(std::lround((yhi - v) / (yhi - ylo) * (ph - 1))); };
  for (double v : xt) img.vline(to_px(v), top, bottom, light);
  for (double v : yt) img.hline(left, right, to_py(v), light);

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

  // Frame, ticks, labels.
  img.hline(left - 1, right + 1, top - 1, black);
  img.hline(left - 1, right + 1, bottom + 1, black);
  img.vline(left - 1, top - 1, bottom + 1, black);
  img.vline(right + 1, top - 1, bottom + 1, black);
  for (double v : xt) {
    const int x = to_px(v);
    img.vline(x, bottom + 1, bottom + 6, black);
    const auto s = label(v);
    img.text(x - rgb_image::text_width(s, 2) / 2, bottom + 12, s, black, 2);
  }
  for (double v : yt) {
    const int y = to_py(v);
    img.hline(left - 6, left - 1, y, black);
    const auto s = label(v);
    img.text(left - 10 - rgb_image::text_width(s, 1), y - 3, s, black, 1);
  }
  const std::string xname = axis_name;
  img.text(left + pw / 2 - rgb_image::text_width(xname, 2) / 2, bottom + 38, xname, black, 2);
  const std::string yname = to_string(coord) + " [" + coord_unit(coord) + "] at phase 2 pi";
  img.text_vertical(14, top + ph / 2 + rgb_image::text_width(yname, 2) / 2, yname, black, 2);
  img.text(left, 14, title, black, 2);

  // Legend strip with the ranges and the density scale.
  const int ly = H - 66;
  img.fill_rect(0, ly - 6, W - 1, H - 1, rgb{245, 245, 245});
  img.hline(0, W - 1, ly - 6, grey);
  const std::string l1 = axis_name + ": " + label(r.axis_values.front()) + " .. " + label(r.axis_values.back()) +
                         " (" + std::to_string(r.count) + " samples)    " + to_string(coord) + ": " + label(vlo) +
                         " .. " + label(vhi) + " " + coord_unit(coord);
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
