// The registry that backends add themselves to and drivers ask.
#include <algorithm>
#include <mutex>

#include "rotorsweep/backend.hpp"
#include "rotorsweep/error.hpp"

namespace rotorsweep {

namespace {

struct registry {
  std::mutex mutex;
  std::vector<backend_kind> kinds;
};

registry& the_registry() {
  static registry r;
  return r;
}

const backend_kind* find_kind(const std::vector<backend_kind>& kinds, const std::string& name) {
  for (const auto& k : kinds)
    if (k.name == name) return &k;
  return nullptr;
}

}  // namespace

void register_backend(backend_kind kind) {
  auto& r = the_registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.kinds.erase(std::remove_if(r.kinds.begin(), r.kinds.end(),
                               [&](const backend_kind& k) { return k.name == kind.name; }),
                r.kinds.end());
  r.kinds.push_back(std::move(kind));
  std::stable_sort(r.kinds.begin(), r.kinds.end(),
                   [](const backend_kind& a, const backend_kind& b) { return a.rank > b.rank; });
}

std::vector<backend_kind> registered_backends() {
  auto& r = the_registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  return r.kinds;
}

std::vector<std::string> available_backends() {
  std::vector<std::string> out;
  for (const auto& k : registered_backends())
    if (k.usable()) out.push_back(k.name);
  return out;
}

std::vector<backend_variant> backend_variants(int threads) {
  std::vector<backend_variant> out;
  const auto kinds = registered_backends();
  // Listed from the reference up: scalar first, as the tests and the bench's ratios expect.
  for (auto it = kinds.rbegin(); it != kinds.rend(); ++it)
    if (it->usable()) {
      auto v = it->variants(threads);
      out.insert(out.end(), v.begin(), v.end());
    }
  return out;
}

std::unique_ptr<backend> make_backend(const backend_options& opts) {
  if (opts.threads < 0) throw input_error(field("threads") + " must be >= 0 (0 = all cores)");
  if (opts.threads > 4096) throw input_error(field("threads") + " must be at most 4096, got " + std::to_string(opts.threads));
  if (!opts.gpus.empty() && opts.name != "cuda" && opts.name != "auto")
    throw input_error(field("gpus") + " applies to the cuda backend, not '" + opts.name + "'");
  if (!opts.simd_arch.empty() && opts.name != "simd" && opts.name != "auto")
    throw input_error(field("simd_arch") + " applies to the simd backend, not '" + opts.name + "'");
  const auto kinds = registered_backends();
  std::string name = opts.name;
  if (name == "auto") {
    // Naming GPUs asks for the CUDA backend: without a GPU that is an error, not a quiet CPU
    // run; naming an instruction set asks for SIMD.
    if (!opts.gpus.empty())
      name = "cuda";
    else if (!opts.simd_arch.empty())
      name = "simd";
    else
      for (const auto& k : kinds)
        if (k.usable()) {
          name = k.name;
          break;
        }
  }
  if (const backend_kind* k = find_kind(kinds, name)) return k->make(opts);
  std::string known = "auto";
  for (auto it = kinds.rbegin(); it != kinds.rend(); ++it) known += ", " + it->name;
  if (name == "auto") throw input_error("no backend is registered in this program");
  throw input_error("unknown backend '" + opts.name + "' (known: " + known + ")");
}

}  // namespace rotorsweep
