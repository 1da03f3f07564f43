#include "rotorsweep/analysis.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "rotorsweep/map.hpp"

namespace rotorsweep {

namespace {

// Mean and standard deviation of at(i) over i < M (one component of a lane's scaled sections).
template <class At>
void cloud_moments(At&& at, int M, double& mean, double& sd) {
  mean = 0;
  for (int i = 0; i < M; ++i) mean += at(i);
  mean /= M;
  double var = 0;
  for (int i = 0; i < M; ++i) var += (at(i) - mean) * (at(i) - mean);
  sd = std::sqrt(var / M);
}

// Two section clouds match in a component: means within 0.35 of the larger standard
// deviation, deviations within a factor 1.4 (both at least tol); robust to the sampling of a
// chaotic attractor by M points.
bool same_cloud(double mean_a, double sd_a, double mean_b, double sd_b, double tol) {
  const double big = std::max({sd_a, sd_b, tol}), small = std::max(std::min(sd_a, sd_b), tol);
  return std::fabs(mean_a - mean_b) <= 0.35 * big && big <= 1.4 * small;
}

}  // namespace

std::array<double, 4> section_scale(const model_params& p) {
  if (p.model != kernels::rotor_model) return {1, 1, 1, 1};
  const double d = p.R - p.L;
  return {d, d, d * p.omega_n(), d * p.omega_n()};
}

int detect_period(const double* sec, int count, const model_params& p, const period_settings& s) {
  const auto scale = section_scale(p);
  for (int i = 0; i < 4 * count; ++i)
    if (!std::isfinite(sec[i])) return 0;
  for (int per = 1; per <= s.max_period && 2 * per <= count; ++per) {
    bool ok = true;
    for (int i = 0; ok && i + per < count; ++i)
      for (int c = 0; c < 4; ++c)
        if (!(std::fabs(sec[4 * (i + per) + c] - sec[4 * i + c]) / scale[c] < s.tol)) {
          ok = false;
          break;
        }
    if (ok) return per;
  }
  return 0;
}

int settled_period(const double* sec, int count, const model_params& p, const adaptive_settings& s) {
  const auto scale = section_scale(p);
  // The orbit's own size, not the clearance: orbits of the y0 maps are a few nanometres
  // across. The floor keeps a lane that converges onto the origin from never settling.
  double size = 1e-12;
  for (int i = 0; i < 4 * count; ++i) {
    if (!std::isfinite(sec[i])) return 0;
    size = std::max(size, std::fabs(sec[i]) / scale[i % 4]);
  }
  const double tol = s.tol * size;
  for (int per = 1; per <= s.max_period && s.repeats + per <= count; ++per) {
    bool ok = true;
    for (int i = count - s.repeats; ok && i < count; ++i)
      for (int c = 0; c < 4; ++c)
        if (!(std::fabs(sec[4 * i + c] - sec[4 * (i - per) + c]) / scale[c] <= tol)) {
          ok = false;
          break;
        }
    if (ok) return per;
  }
  return 0;
}

void floquet_exponents(const double* m, int dim, double time, double* out) {
  Eigen::MatrixXd a(dim, dim);
  bool finite = true;
  for (int c = 0; c < dim; ++c)
    for (int r = 0; r < dim; ++r) {
      a(r, c) = m[c * dim + r];
      finite = finite && std::isfinite(a(r, c));
    }
  if (!finite) {
    std::fill(out, out + dim, std::nan(""));
    return;
  }
  const Eigen::VectorXcd mu = Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues();
  for (int k = 0; k < dim; ++k) out[k] = std::log(std::abs(mu(k))) / time;
  std::sort(out, out + dim, [](double x, double y) { return x > y; });
}

std::vector<std::int32_t> detect_periods(const std::vector<double>& sections, int S,
                                         const std::vector<model_params>& params, int starts,
                                         const period_settings& s) {
  const std::size_t lanes = params.size() * static_cast<std::size_t>(starts);
  std::vector<std::int32_t> out(lanes);
  for (std::size_t l = 0; l < lanes; ++l)
    out[l] = detect_period(sections.data() + l * S * 4, S, params[l / starts], s);
  return out;
}

int count_attractors(const double* sec, int M, const std::int32_t* periods, const std::uint8_t* flags, int K,
                     const model_params& p, double tol) {
  const auto scale = section_scale(p);
  auto at = [&](int k, int i, int c) { return sec[(std::size_t(k) * M + i) * 4 + c] / scale[c]; };
  auto same = [&](int a, int b) {
    if (periods[a] != periods[b]) return false;
    const int per = periods[a];
    if (per > 0) {
      for (int j = 0; j < per; ++j) {
        double worst = 0;
        for (int c = 0; c < 4; ++c) worst = std::max(worst, std::fabs(at(a, M - 1, c) - at(b, M - 1 - j, c)));
        if (worst < tol) return true;
      }
      return false;
    }
    // Not periodic: the two section clouds have the same centre and spread in every component.
    for (int c = 0; c < 4; ++c) {
      double mean[2], sd[2];
      for (int w = 0; w < 2; ++w)
        cloud_moments([&](int i) { return at(w ? b : a, i, c); }, M, mean[w], sd[w]);
      if (!same_cloud(mean[0], sd[0], mean[1], sd[1], tol)) return false;
    }
    return true;
  };
  std::vector<int> root(K);
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int a) {
    while (root[a] != a) a = root[a] = root[root[a]];
    return a;
  };
  for (int a = 0; a < K; ++a)
    for (int b = a + 1; b < K; ++b)
      if (!flags[a] && !flags[b] && find(a) != find(b) && same(a, b)) root[find(b)] = find(a);
  int n = 0;
  for (int a = 0; a < K; ++a)
    if (!flags[a] && find(a) == a) ++n;
  return n;
}

void basin_signature(const double* sec, int M, int per, const model_params& p, double* out) {
  const auto scale = section_scale(p);
  auto at = [&](int i, int c) { return sec[std::size_t(i) * 4 + c] / scale[c]; };
  int best = M - 1;
  for (int j = 1; j < per; ++j)
    if (at(M - 1 - j, 0) < at(best, 0)) best = M - 1 - j;
  for (int c = 0; c < 4; ++c) {
    out[c] = per > 0 ? at(best, c) : std::nan("");
    cloud_moments([&](int i) { return at(i, c); }, M, out[4 + c], out[8 + c]);
  }
}

std::vector<std::int32_t> label_basins(const std::vector<double>& sig, const std::vector<double>& periods,
                                       const std::vector<double>& flags, double tol,
                                       const std::array<double, 4>& scale,
                                       std::vector<basin_attractor>& out) {
  constexpr int S = basin_signature_values;
  const std::size_t pixels = periods.size();
  std::vector<std::int32_t> id(pixels, 0);
  std::vector<std::size_t> reps;  // the first pixel of each attractor
  out.clear();
  auto same = [&](std::size_t a, std::size_t b) {
    if (periods[a] != periods[b]) return false;
    const double* x = sig.data() + a * S;
    const double* y = sig.data() + b * S;
    if (periods[a] > 0) {
      double worst = 0;
      for (int c = 0; c < 4; ++c) worst = std::max(worst, std::fabs(x[c] - y[c]));
      return worst < tol;
    }
    // As count_attractors: the same centre and spread in every component.
    for (int c = 0; c < 4; ++c)
      if (!same_cloud(x[4 + c], x[8 + c], y[4 + c], y[8 + c], tol)) return false;
    return true;
  };
  for (std::size_t p = 0; p < pixels; ++p) {
    if (flags[p] != 0) continue;
    std::size_t k = 0;
    while (k < reps.size() && !same(reps[k], p)) ++k;
    if (k == reps.size()) {
      reps.push_back(p);
      basin_attractor a;
      a.period = static_cast<int>(periods[p]);
      for (int c = 0; c < 4; ++c) a.point[c] = sig[p * S + (a.period > 0 ? c : 4 + c)] * scale[c];
      a.first_pixel = static_cast<std::int64_t>(p);
      out.push_back(a);
    }
    id[p] = static_cast<std::int32_t>(k + 1);
    ++out[k].pixels;
  }
  return id;
}

}  // namespace rotorsweep
