// Runtime dispatch to the best instruction set the CPU supports (xsimd's cpuid), compiled for
// the baseline so it runs everywhere.
#include <memory>
#include <string>
#include <vector>
#include <xsimd/config/xsimd_cpuid.hpp>

#include "rotorsweep/error.hpp"
#include "rotorsweep/simd_backend.hpp"
#include "simd_table.hpp"

namespace rotorsweep {

namespace {

struct candidate {
  const simd::kernel_table* table;
  bool supported;
};

// Best first.
std::vector<candidate> compiled() {
  const auto a = xsimd::available_architectures();
  std::vector<candidate> c;
  (void)a;
#ifdef ROTORSWEEP_SIMD_AVX512F
  c.push_back({&simd::table_avx512f, a.avx512f != 0});
#endif
#ifdef ROTORSWEEP_SIMD_AVX2
  c.push_back({&simd::table_avx2, a.fma3_avx2 != 0});
#endif
#ifdef ROTORSWEEP_SIMD_SSE4_2
  c.push_back({&simd::table_sse4_2, a.sse4_2 != 0});
#endif
#ifdef ROTORSWEEP_SIMD_NEON64
  c.push_back({&simd::table_neon64, a.neon64 != 0});
#endif
  return c;
}

class simd_backend final : public backend {
 public:
  simd_backend(const simd::kernel_table* t, int threads) : t_(t), threads_(resolve_threads(threads)) {}
  std::string name() const override { return "simd"; }
  std::string instruction_set() const override { return t_->name; }
  int threads() const override { return threads_; }
  void advance(ensemble<double>& e, const trig_table<double>& t, const advance_request& req) override {
    t_->advance_double(e, t, req, threads_);
  }
  void advance(ensemble<float>& e, const trig_table<float>& t, const advance_request& req) override {
    t_->advance_float(e, t, req, threads_);
  }

 private:
  const simd::kernel_table* t_;
  int threads_;
};

}  // namespace

std::vector<simd_arch_info> simd_archs() {
  std::vector<simd_arch_info> out;
  for (const auto& c : compiled())
    out.push_back({c.table->name, c.table->description, c.table->width_double, c.table->width_float, c.supported});
  return out;
}

std::unique_ptr<backend> make_simd_backend(int threads, const std::string& arch) {
  const auto c = compiled();
  std::string known;
  for (const auto& k : c) known += (known.empty() ? "" : ", ") + std::string(k.table->name);
  for (const auto& k : c) {
    if (!arch.empty() && arch != k.table->name) continue;
    if (k.supported) return std::make_unique<simd_backend>(k.table, threads);
    if (!arch.empty())
      throw input_error("--simd-arch " + arch + ": this CPU does not support it (compiled: " + known + ")");
  }
  if (!arch.empty()) throw input_error("unknown --simd-arch '" + arch + "' (compiled: " + known + ")");
  return nullptr;
}

}  // namespace rotorsweep
