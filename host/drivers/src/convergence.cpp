#include "rotorsweep/convergence.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "rotorsweep/error.hpp"
#include "rotorsweep/output.hpp"

namespace rotorsweep {

std::string to_string(sample_kind k) {
  switch (k) {
    case sample_kind::regular:
      return "regular";
    case sample_kind::irregular:
      return "irregular";
    default:
      return "flagged";
  }
}

namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double max_of(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
}

}  // namespace

convergence_report assess_convergence(const convergence_runs& r) {
  const std::size_t per = r.per_sample;
  if (per == 0 || r.coarse.size() != r.mid.size() || r.mid.size() != r.fine.size() || r.fine.size() % per)
    throw std::invalid_argument("assess_convergence: the three runs differ in size");
  const std::size_t n = r.fine.size() / per;
  if (r.kinds.size() != n) throw std::invalid_argument("assess_convergence: one kind per sample");
  const std::vector<int> groups = r.group_of.empty() ? std::vector<int>{0} : r.group_of;
  const int ngroups = *std::max_element(groups.begin(), groups.end()) + 1;
  convergence_report out;
  out.order.assign(n, std::nan(""));
  out.error.assign(n, std::nan(""));
  out.kinds = r.kinds;
  std::vector<double> orders, errors, irregular_errors;
  for (std::size_t i = 0; i < n; ++i) {
    const sample_kind kind = r.kinds[i];
    if (kind == sample_kind::flagged) {
      ++out.flagged;
      continue;
    }
    // Sizes per group (the 4N run's largest magnitude), then the largest scaled differences.
    std::vector<double> size(ngroups, 1.0);
    if (r.relative) {
      std::fill(size.begin(), size.end(), 0.0);
      for (std::size_t k = 0; k < per; ++k) {
        double& s = size[groups[k % groups.size()]];
        s = std::max(s, std::fabs(r.fine[i * per + k]));
      }
    }
    double e1 = 0, e2 = 0;
    bool finite = true;
    for (std::size_t k = 0; k < per; ++k) {
      const double s = size[groups[k % groups.size()]];
      const double a = r.coarse[i * per + k], b = r.mid[i * per + k], c = r.fine[i * per + k];
      finite = finite && std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
      if (!(s > 0)) continue;
      e1 = std::max(e1, std::fabs(a - b) / s);
      e2 = std::max(e2, std::fabs(b - c) / s);
    }
    if (!finite) {
      ++out.flagged;
      out.kinds[i] = sample_kind::flagged;
      continue;
    }
    // Richardson: with q_N - q = C N^-p, the 4N run is off by |q_2N - q_4N| / (2^p - 1).
    double error = e2;
    if (e1 > 0 && e2 > 0) {
      const double p = std::log2(e1 / e2);
      out.order[i] = p;
      if (p >= 1) error = e2 / (std::exp2(p) - 1);
    } else if (e2 == 0) {
      error = 0;  // the same numbers at 2N and 4N (no contact: the free flight is exact to rounding)
    }
    out.error[i] = error;
    if (kind == sample_kind::regular) {
      ++out.regular;
      errors.push_back(error);
      if (std::isfinite(out.order[i])) {
        orders.push_back(out.order[i]);
        if (out.order[i] < 1) ++out.pre_asymptotic;
      }
    } else {
      ++out.irregular;
      irregular_errors.push_back(error);
    }
  }
  out.median_order = median_of(orders);
  out.median_error = median_of(errors);
  out.max_error = max_of(errors);
  out.irregular_median_error = median_of(irregular_errors);
  out.irregular_max_error = max_of(irregular_errors);
  return out;
}

namespace {

namespace fs = std::filesystem;

nlohmann::ordered_json manifest(const std::string& identity, const std::vector<int>& steps) {
  nlohmann::ordered_json j;
  j["converge"] = nlohmann::json::parse(identity);
  j["steps_per_rev"] = steps;
  j["complete"] = false;
  return j;
}

double or_null(double v) { return std::isfinite(v) ? v : std::nan(""); }

}  // namespace

void check_convergence_folder(const std::string& dir, const std::string& identity) {
  const fs::path d(dir);
  std::error_code ec;
  if (!fs::exists(d, ec)) return;
  if (!fs::is_directory(d, ec)) throw input_error(field("out") + ": " + dir + " is not a folder");
  if (fs::is_empty(d, ec)) return;
  const fs::path m = d / "converge.json";
  if (!fs::exists(m, ec))
    throw input_error(field("out") + ": " + dir +
                      " holds files that are not a convergence run's; give a new or empty folder");
  nlohmann::json j;
  try {
    std::ifstream in(m);
    j = nlohmann::json::parse(in);
  } catch (const std::exception&) {
    throw input_error(field("out") + ": " + m.string() + " cannot be read; give a new or empty folder");
  }
  if (!j.contains("converge") || j["converge"] != nlohmann::json::parse(identity))
    throw input_error(field("out") + ": " + dir +
                      " holds a convergence run of another job (see converge.json); give a new folder");
}

void begin_convergence_folder(const std::string& dir, const std::string& identity,
                              const std::vector<int>& steps) {
  fs::create_directories(dir);
  write_file_atomic(fs::path(dir) / "converge.json", manifest(identity, steps).dump(2) + "\n");
}

void write_convergence_outputs(const std::string& dir, const std::string& identity,
                               const std::vector<int>& steps, const std::string& quantity,
                               const std::vector<std::int64_t>& shape, const convergence_report& r) {
  const fs::path d(dir);
  write_npy(d / "order.npy", r.order, shape);
  write_npy(d / "error.npy", r.error, shape);
  std::vector<std::uint8_t> kinds(r.kinds.size());
  for (std::size_t i = 0; i < kinds.size(); ++i) kinds[i] = static_cast<std::uint8_t>(r.kinds[i]);
  write_npy(d / "kind.npy", kinds, shape);
  auto j = manifest(identity, steps);
  j["quantity"] = quantity;
  j["regular"] = {{"samples", r.regular},
                  {"median_order", or_null(r.median_order)},
                  {"median_error", or_null(r.median_error)},
                  {"max_error", or_null(r.max_error)},
                  {"order_below_1", r.pre_asymptotic}};
  j["irregular"] = {{"samples", r.irregular},
                    {"median_error", or_null(r.irregular_median_error)},
                    {"max_error", or_null(r.irregular_max_error)}};
  j["flagged"] = r.flagged;
  j["files"] = {{"order.npy", "observed order log2(|q_N - q_2N| / |q_2N - q_4N|), NaN where undefined"},
                {"error.npy", "estimated error of the finest run (Richardson)"},
                {"kind.npy", "0 regular, 1 irregular (aperiodic or chaotic), 2 flagged"}};
  j["complete"] = true;
  write_file_atomic(d / "converge.json", j.dump(2) + "\n");
}

}  // namespace rotorsweep
