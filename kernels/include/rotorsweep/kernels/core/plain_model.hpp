// Models without the bladed rotor's machinery (no trigonometry table, no contact screen, no
// free-flight matrix step): a state of up to four components and a right-hand side with its
// Jacobian, written once and templated on the number type, integrated by plain fixed-step
// RK4 on every backend. The built-in ones are in kernels/models/, the list in model_list.hpp;
// docs/models.md says how to add one.
//
// A model M is a struct with
//   static constexpr const char* name, *title;        // `--model NAME`, a line for `info`
//   static constexpr int dim;                          // 1..max_state_dim
//   static constexpr plain_param params[];             // its parameters, defaults, units
//   static constexpr plain_component state[dim];       // the state's components
//   static constexpr double initial[dim];              // the default initial state
//   static double section_time(const double* p);       // time between Poincare sections
//   static std::string check(const double* p);         // "" or why p is not a valid model
//   template <class T> ROTORSWEEP_HD static void rhs(const T* p, const T& t, const T* x, T* f);
//   template <class T> ROTORSWEEP_HD static void jacobian(const T* p, const T& t, const T* x,
//                                                          T (*J)[dim]);  // J[i][j] = df_i/dx_j
// p holds the parameters in table order (rounded to T once); t is the time since the last
// section (a forcing of period section_time sees the same phase at every section). Optional:
//   template <class T> ROTORSWEEP_HD static T amplitude2(const T* x);  // default x[0]^2
//   template <class T> ROTORSWEEP_HD static T force(const T* p, const T& t, const T* x);
//        // a contact force >= 0: the max_force and contact_fraction observables (default none)
//   static double runaway_radius(const double* p);  // default 1e6: beyond it a lane is stopped
//   static constexpr plain_bench bench;  // the ensemble `rotorsweep bench --model` times
#pragma once

#include <cmath>
#include <concepts>

#include "rotorsweep/kernels/core/config.hpp"
#include "rotorsweep/kernels/core/lanes.hpp"

namespace rotorsweep::kernels {

/// Components a lane's state holds (the ensemble's four state rows).
inline constexpr int max_state_dim = 4;
/// Per-lane coefficient slots of a plain model: the step h, 1 / runaway radius^2, then the
/// model's parameters in table order.
enum plain_slot : int { plain_step = 0, plain_inv_bound2 = 1, plain_first_param = 2 };
/// Parameters a plain model may have (the coefficient slots left after the two above).
inline constexpr int max_plain_params = 20;

/// A row of a plain model's parameter table.
struct plain_param {
  const char* name;
  const char* unit;
  double value;  // default
  const char* meaning;
};

/// The ensemble `rotorsweep bench --model NAME` times: parameter `swept` spread from..to over
/// the lanes, parameter `time` set so that a section is N steps of `step`, every lane from
/// `initial`. Without it: the defaults, the first parameter spread by +-10 %.
struct plain_bench {
  int swept;
  double from, to;
  int time;
  double step;
  double initial[4];
};

/// A component of a plain model's state.
struct plain_component {
  const char* name;
  const char* unit;
};

template <class M>
concept plain_model = requires(const double* p, const double* x, double* f, double (*J)[M::dim]) {
  { M::name } -> std::convertible_to<const char*>;
  { M::section_time(p) } -> std::convertible_to<double>;
  M::template rhs<double>(p, 0.0, x, f);
  M::template jacobian<double>(p, 0.0, x, J);
}
&&(M::dim >= 1 && M::dim <= max_state_dim);

template <class M, class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE T plain_amplitude2(const T* x) {
  if constexpr (requires { M::template amplitude2<T>(x); })
    return M::template amplitude2<T>(x);
  else
    return x[0] * x[0];
}

template <class M>
inline constexpr bool has_force = requires(const double* p, const double* x) {
  M::template force<double>(p, 0.0, x);
};

template <class M>
inline double plain_runaway_radius(const double* p) {
  if constexpr (requires { M::runaway_radius(p); })
    return M::runaway_radius(p);
  else
    return 1e6;
}

/// Tangent vectors a plain model's lane carries in a mode: the whole spectrum's dim, or one.
template <class M>
ROTORSWEEP_HD ROTORSWEEP_INLINE constexpr int plain_tangents(lyapunov_mode m) {
  return m == lyapunov_mode::variational ? M::dim : m == lyapunov_mode::tangent ? 1 : 0;
}

/// The per-step observers of a plain lane (the rotor's step_observers by another name, so
/// that the storage rows are shared): the model's force and amplitude.
template <class T>
struct plain_observers {
  T max_force;
  T max_amplitude2;
  T contact;  // steps of this section interval whose force was > 0
};

/// One RK4 step of h from time t (hh = h / 2, h6 = h / 6, formed once by the caller): the state
/// and V tangent vectors (each dx/dt = J(x) v) by the classic four stages, the tangents at each
/// stage's state.
template <class M, int V, class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE void plain_rk4_step(const T* p, const T& t, const T& h, const T& hh,
                                                    const T& h6, T* x, T (*y)[M::dim]) {
  constexpr int D = M::dim;
  T k[D], acc[D], s[D];
  T ky[V > 0 ? V : 1][D], ay[V > 0 ? V : 1][D], sy[V > 0 ? V : 1][D];
  T J[D][D];
  // k (and the tangents' ky) at one stage.
  auto stage = [&](const T& ts, const T* xs, const T(*ys)[D]) {
    M::template rhs<T>(p, ts, xs, k);
    if constexpr (V > 0) {
      M::template jacobian<T>(p, ts, xs, J);
      for (int v = 0; v < V; ++v)
        for (int i = 0; i < D; ++i) {
          T a = J[i][0] * ys[v][0];
          for (int j = 1; j < D; ++j) a = mul_add(J[i][j], ys[v][j], a);
          ky[v][i] = a;
        }
    }
    (void)ys;
  };
  // acc = k1 + 2 k2 + 2 k3 + k4, the first stage taken as it is (no multiply by 1, no add of 0).
  auto accumulate = [&](int stage_index) {
    for (int i = 0; i < D; ++i)
      acc[i] = stage_index == 0 ? k[i] : stage_index == 3 ? acc[i] + k[i] : mul_add(T(2), k[i], acc[i]);
    for (int v = 0; v < V; ++v)
      for (int i = 0; i < D; ++i)
        ay[v][i] = stage_index == 0   ? ky[v][i]
                   : stage_index == 3 ? ay[v][i] + ky[v][i]
                                      : mul_add(T(2), ky[v][i], ay[v][i]);
  };
  auto advance_to = [&](const T& step) {
    for (int i = 0; i < D; ++i) s[i] = mul_add(step, k[i], x[i]);
    for (int v = 0; v < V; ++v)
      for (int i = 0; i < D; ++i) sy[v][i] = mul_add(step, ky[v][i], y[v][i]);
  };
  stage(t, x, y);
  accumulate(0);
  advance_to(hh);
  stage(t + hh, s, sy);
  accumulate(1);
  advance_to(hh);
  stage(t + hh, s, sy);
  accumulate(2);
  advance_to(h);
  stage(t + h, s, sy);
  accumulate(3);
  for (int i = 0; i < D; ++i) x[i] = mul_add(h6, acc[i], x[i]);
  for (int v = 0; v < V; ++v)
    for (int i = 0; i < D; ++i) y[v][i] = mul_add(h6, ay[v][i], y[v][i]);
}

/// N steps from one section to the next, observers at every step's start.
template <class M, int V, class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE void plain_section(const T* p, const T& h, int N, T* x, T (*y)[M::dim],
                                                   plain_observers<T>& ob) {
  ob.contact = T(0);
  const T hh = T(0.5) * h, h6 = h / T(6);
  for (int n = 0; n < N; ++n) {
    const T t = T(n) * h;
    ob.max_amplitude2 = max(plain_amplitude2<M, T>(x), ob.max_amplitude2);
    if constexpr (has_force<M>) {
      const T f = M::template force<T>(p, t, x);
      ob.max_force = max(f, ob.max_force);
      ob.contact += select(f > T(0), T(1), T(0));
    }
    plain_rk4_step<M, V>(p, t, h, hh, h6, x, y);
  }
}

/// At a section: a lane that is non-finite or beyond the runaway radius becomes NaN (and
/// stays so); returns the mask of good lanes.
template <class M, class T>
ROTORSWEEP_HD ROTORSWEEP_INLINE auto plain_close(T* x, const T& inv_bound2) {
  T r2 = x[0] * x[0];
  for (int i = 1; i < M::dim; ++i) r2 = mul_add(x[i], x[i], r2);
  const auto ok = r2 * inv_bound2 < T(1);  // NaN and inf fail
  for (int i = 0; i < M::dim; ++i) x[i] = select(ok, x[i], T(NAN));
  return ok;
}

/// The twin's step at a section (renormalise_twin in the plain state): ln(d / eps) into
/// log_sum, w back to distance eps from s; a twin that collapsed is re-seeded along
/// (1, ..., 1) / sqrt(dim) and adds nothing.
template <int D, class T, class Acc>
ROTORSWEEP_HD ROTORSWEEP_INLINE void renormalise_plain_twin(const T* s, T* w, Acc& log_sum, const T& eps) {
  using std::log;
  using std::sqrt;
  T d2 = T(0);
  for (int i = 0; i < D; ++i) d2 = mul_add(w[i] - s[i], w[i] - s[i], d2);
  const T d = sqrt(d2);
  const auto good = d > T(0);
  const T k = select(good, eps / d, T(0));
  const T seed = eps / T(sqrt(double(D)));
  for (int i = 0; i < D; ++i) w[i] = s[i] + select(good, (w[i] - s[i]) * k, seed);
  log_sum += select(good, log(d / eps), T(0));
}

/// Modified Gram-Schmidt of V tangent vectors of dimension D; log_r[j] accumulates ln |R_jj|.
template <int D, int V, class T, class Acc>
ROTORSWEEP_HD ROTORSWEEP_INLINE void orthonormalise_plain(T (*y)[D], Acc* log_r) {
  using std::log;
  using std::sqrt;
  for (int j = 0; j < V; ++j) {
    for (int i = 0; i < j; ++i) {
      T c = T(0);
      for (int q = 0; q < D; ++q) c = mul_add(y[i][q], y[j][q], c);
      for (int q = 0; q < D; ++q) y[j][q] = y[j][q] - c * y[i][q];
    }
    T n2 = T(0);
    for (int q = 0; q < D; ++q) n2 = mul_add(y[j][q], y[j][q], n2);
    const T norm = sqrt(n2);
    const T inv = T(1) / norm;
    for (int q = 0; q < D; ++q) y[j][q] = y[j][q] * inv;
    log_r[j] += log(norm);
  }
}

/// `revs` sections of a plain lane group in mode Mode: the state x, a twin w (twin mode) or
/// the tangents y (variational: dim of them, tangent: one), their running sums in double
/// (logs: the twin's one, or one per tangent), the observers; sink(rev, x, observers, ok) at
/// every section. p: the lane's coefficient slots (plain_slot).
template <class M, lyapunov_mode Mode, class T, class Acc, class Sink>
ROTORSWEEP_HD ROTORSWEEP_INLINE void integrate_plain_sections(const T* q, int N, int revs, T* x, T* w,
                                                              T (*y)[M::dim], Acc* logs,
                                                              plain_observers<T>& ob, const T& eps,
                                                              Sink&& sink) {
  constexpr int V = plain_tangents<M>(Mode);
  const T* p = q + plain_first_param;
  const T h = q[plain_step], inv_bound2 = q[plain_inv_bound2];
  for (int r = 0; r < revs; ++r) {
    plain_section<M, V>(p, h, N, x, y, ob);
    if constexpr (Mode == lyapunov_mode::twin) {
      plain_observers<T> twin_ob{T(0), T(0), T(0)};  // the twin's own, not reported
      plain_section<M, 0>(p, h, N, w, y, twin_ob);
    }
    const auto ok = plain_close<M>(x, inv_bound2);
    if constexpr (Mode == lyapunov_mode::twin)
      renormalise_plain_twin<M::dim>(x, w, logs[0], eps);
    else if constexpr (V > 0)
      orthonormalise_plain<M::dim, V>(y, logs);
    sink(r, x, ob, ok);
  }
  (void)w;
  (void)eps;
}

/// Advances lane i of SoA storage by `revs` sections (the scalar backend's loop body and a
/// GPU thread's work). The state's components are the rows x, y, vx, vy in order; the
/// observers use the rotor's rows (max_force_h, max_r2).
template <class M, lyapunov_mode Mode, class T, class Lanes>
ROTORSWEEP_HD ROTORSWEEP_INLINE void advance_plain_lane(const Lanes& d, long long i, int N, int revs,
                                                        const lane_outputs<T>& out, T eps) {
  constexpr int D = M::dim;
  constexpr int V = plain_tangents<M>(Mode);
  T* const rows[4] = {d.x, d.y, d.vx, d.vy};
  T* const twin_rows[4] = {d.tx, d.ty, d.tvx, d.tvy};
  T q[plain_first_param + max_plain_params];
  for (int c = 0; c < plain_first_param + max_plain_params; ++c) q[c] = d.coeffs[c][i];
  T x[D], w[D], y[V > 0 ? V : 1][D];
  for (int c = 0; c < D; ++c) x[c] = rows[c][i];
  if constexpr (Mode == lyapunov_mode::twin)
    for (int c = 0; c < D; ++c) w[c] = twin_rows[c][i];
  for (int v = 0; v < V; ++v)
    for (int c = 0; c < D; ++c) y[v][c] = d.tangent[4 * v + c][i];
  double logs[V > 0 ? V : 1];
  if constexpr (Mode == lyapunov_mode::twin) logs[0] = d.log_sum[i];
  for (int v = 0; v < V; ++v) logs[v] = d.log_r[v][i];
  plain_observers<T> ob{d.max_force_h[i], d.max_r2[i], T(0)};
  auto sink = [&](int r, const T* s, const plain_observers<T>& o, bool ok) {
    T c[4] = {T(0), T(0), T(0), T(0)};
    for (int k = 0; k < D; ++k) c[k] = s[k];
    out.record(i, r, c[0], c[1], c[2], c[3], o.contact, ok);
  };
  integrate_plain_sections<M, Mode>(q, N, revs, x, w, y, logs, ob, eps, sink);
  for (int c = 0; c < D; ++c) rows[c][i] = x[c];
  if constexpr (Mode == lyapunov_mode::twin) {
    for (int c = 0; c < D; ++c) twin_rows[c][i] = w[c];
    d.log_sum[i] = logs[0];
  }
  for (int v = 0; v < V; ++v) {
    for (int c = 0; c < D; ++c) d.tangent[4 * v + c][i] = y[v][c];
    d.log_r[v][i] = logs[v];
  }
  d.max_force_h[i] = ob.max_force;
  d.max_r2[i] = ob.max_amplitude2;
}

}  // namespace rotorsweep::kernels
