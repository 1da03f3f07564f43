#include "rotorsweep/colormap.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace rotorsweep {

namespace {

std::uint8_t byte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
}

}  // namespace

rgb viridis(double t) {
  // A degree-6 polynomial fit of matplotlib's viridis (M. Zucker), within ~1 % everywhere.
  t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  static constexpr double c[7][3] = {{0.2777273272234177, 0.005407344544966578, 0.3340998053353061},
                                     {0.1050930431085774, 1.404613529898575, 1.384590162594685},
                                     {-0.3308618287255563, 0.214847559468213, 0.09509516302823659},
                                     {-4.634230498983486, -5.799100973351585, -19.33244095627987},
                                     {6.228269936347081, 14.17993336680509, 56.69055260068105},
                                     {4.776384997670288, -13.74514537774601, -65.35303263337234},
                                     {-5.435455855934631, 4.645852612178535, 26.3124352495832}};
  double v[3];
  for (int k = 0; k < 3; ++k) {
    double a = c[6][k];
    for (int i = 5; i >= 0; --i) a = c[i][k] + t * a;
    v[k] = a;
  }
  return {byte(v[0]), byte(v[1]), byte(v[2])};
}

rgb cool_warm(double t) {
  // K. Moreland's diverging map, sampled at nine points and interpolated.
  static constexpr std::array<std::array<double, 3>, 9> p{{{59, 76, 192},
                                                           {98, 130, 234},
                                                           {141, 176, 254},
                                                           {184, 208, 243},
                                                           {221, 221, 221},
                                                           {245, 196, 173},
                                                           {244, 154, 123},
                                                           {222, 96, 77},
                                                           {180, 4, 38}}};
  t = std::isfinite(t) ? std::clamp(t, -1.0, 1.0) : 0.0;
  const double u = (t + 1.0) * 4.0;
  const int i = std::min(7, static_cast<int>(std::floor(u)));
  const double f = u - i;
  rgb out{};
  std::uint8_t* o[3] = {&out.r, &out.g, &out.b};
  for (int k = 0; k < 3; ++k) *o[k] = byte(((1 - f) * p[i][k] + f * p[i + 1][k]) / 255.0);
  return out;
}

rgb category_colour(int category) {
  static constexpr std::array<rgb, 16> base{{{31, 119, 180},
                                             {255, 127, 14},
                                             {44, 160, 44},
                                             {214, 39, 40},
                                             {148, 103, 189},
                                             {140, 86, 75},
                                             {188, 189, 34},
                                             {23, 190, 207},
                                             {174, 199, 232},
                                             {255, 187, 120},
                                             {152, 223, 138},
                                             {255, 152, 150},
                                             {197, 176, 213},
                                             {196, 156, 148},
                                             {219, 219, 141},
                                             {158, 218, 229}}};
  const int i = ((std::max(1, category) - 1) % 32 + 32) % 32;
  const rgb c = base[i % 16];
  if (i < 16) return c;
  auto dark = [](std::uint8_t v) { return static_cast<std::uint8_t>(std::lround(v * 0.55)); };
  return {dark(c.r), dark(c.g), dark(c.b)};
}

}  // namespace rotorsweep
