/// \file
/// Images of sweep results: density-rendered bifurcation diagrams.
#pragma once

#include <string>
#include <vector>

#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/image.hpp"
#include "rotorsweep/sweep.hpp"

namespace rotorsweep {

/// Which section coordinate goes up the bifurcation diagram.
enum class plot_coord { x, y, vx, vy, r };
/// x | y | vx | vy | r of the rotor; a plain model's component names (by index) and r. Empty:
/// the default, y of the rotor and a plain model's first component.
plot_coord parse_plot_coord(std::string_view text, int model = 0);
std::string to_string(plot_coord c);

/// Swept value across, the chosen coordinate of every recorded section up, each pixel shaded
/// by how many points fall in it (log scale), with a frame, ticks and a legend strip.
rgb_image bifurcation_image(const bifurcation_result& r, const std::string& axis_name, plot_coord coord,
                            const std::string& title);

/// y against the swept value: one point per sample and start (starts per sample in `starts`),
/// consecutive samples of start 0 joined, a zero line when asked, frame, ticks and a legend.
rgb_image curve_image(const std::vector<double>& x, const std::vector<double>& y, int starts,
                      const std::string& x_name, const std::string& y_name, const std::string& title,
                      bool zero_line);

/// How a map's values become colours.
enum class map_scale {
  linear,       // viridis from the smallest to the largest finite value
  log,          // viridis on log10 from the smallest positive value (smaller ones at the bottom)
  diverging,    // cool-warm, symmetric about 0 (Lyapunov exponents)
  categorical,  // one colour per integer value >= 1, zero_colour for 0 (periods, counts)
};

/// A map image: values [NY][NX] (row 0 = y.from, drawn at the bottom), a colour bar or a
/// category legend, the axes with their names and ranges, NaN and flagged pixels magenta.
struct map_image_spec {
  std::vector<double> values;
  std::vector<std::uint8_t> flagged;  // empty or [NY][NX]
  axis_spec x, y;
  std::string x_label, y_label, value_label, title;
  map_scale scale = map_scale::linear;
  rgb zero_colour{25, 25, 25};
  std::string zero_label = "none";
  bool always_zero_entry = false;
};
rgb_image map_image(const map_image_spec& spec);

/// "Nice" tick values covering [lo, hi] (about `target` of them).
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

}  // namespace rotorsweep
