/// \file
/// Images of sweep results: density-rendered bifurcation diagrams.
#pragma once

#include <string>
#include <vector>

#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/image.hpp"

namespace rotorsweep {

/// Which section coordinate goes up the bifurcation diagram.
enum class plot_coord { x, y, vx, vy, r };
plot_coord parse_plot_coord(std::string_view text);
std::string to_string(plot_coord c);

/// Swept value across, the chosen coordinate of every recorded section up, each pixel shaded
/// by how many points fall in it (log scale), with a frame, ticks and a legend strip.
rgb_image bifurcation_image(const bifurcation_result& r, const std::string& axis_name,
                            plot_coord coord, const std::string& title);

/// y against the swept value: one point per sample and start (starts per sample in `starts`),
/// consecutive samples of start 0 joined, a zero line when asked, frame, ticks and a legend.
rgb_image curve_image(const std::vector<double>& x, const std::vector<double>& y, int starts,
                      const std::string& x_name, const std::string& y_name, const std::string& title,
                      bool zero_line);

/// "Nice" tick values covering [lo, hi] (about `target` of them).
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

}  // namespace rotorsweep
