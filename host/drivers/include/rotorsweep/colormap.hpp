/// \file
/// Colour maps for parameter maps: perceptual (viridis-like) for magnitudes, diverging
/// (cool-warm, white at 0) for signed values such as Lyapunov exponents, and a categorical
/// palette for periods and counts.
#pragma once

#include "rotorsweep/image.hpp"

namespace rotorsweep {

/// Viridis for t in [0, 1] (clamped): dark blue-violet to yellow, perceptually uniform.
rgb viridis(double t);
/// Cool-warm for t in [-1, 1] (clamped): blue, light grey at 0, red.
rgb cool_warm(double t);
/// Distinct colours for categories 1, 2, ...: 16 hues, then their darker shades; repeats
/// every 32. Never grey, black or magenta (those mark "none" and NaN).
rgb category_colour(int category);
/// NaN and flagged pixels.
inline constexpr rgb nan_colour{255, 0, 255};
/// "Not periodic" and other "none of the categories" pixels.
inline constexpr rgb none_colour{25, 25, 25};

}  // namespace rotorsweep
