// The one place that knows every backend: scalar (host), SIMD (simd/), CUDA (cuda/).
#include "rotorsweep/backend.hpp"
#include "rotorsweep/cuda_backend.hpp"
#include "rotorsweep/error.hpp"
#include "rotorsweep/simd_backend.hpp"

namespace rotorsweep {

std::vector<std::string> available_backends() {
  std::vector<std::string> out;
  if (!cuda_devices().empty()) out.push_back("cuda");
  for (const auto& a : simd_archs())
    if (a.supported) {
      out.push_back("simd");
      break;
    }
  out.push_back("scalar");
  return out;
}

std::vector<backend_variant> backend_variants(int threads) {
  std::vector<backend_variant> out;
  out.push_back({"scalar", backend_named("scalar", threads)});
  for (const auto& a : simd_archs())
    if (a.supported) {
      std::string label = "simd_" + a.name;
      for (auto& c : label)
        if (c == '.') c = '_';
      auto o = backend_named("simd", threads);
      o.simd_arch = a.name;
      out.push_back({label, o});
    }
  if (!cuda_devices().empty()) {
    out.push_back({"cuda", backend_named("cuda", threads)});
    // The same GPU as two lane ranges, in chunks of 96 lanes: the split and the chunking
    // must not change a byte.
    auto o = backend_named("cuda", threads);
    o.gpus = {0, 0};
    o.cuda_chunk = 96;
    out.push_back({"cuda_split_chunked", o, true});
    // One chunk in pipelined pieces of 64 lanes, the two streams taking turns over one
    // buffer: the same bytes again.
    auto p = backend_named("cuda", threads);
    p.cuda_piece = 64;
    out.push_back({"cuda_pieces", p, true});
  }
  return out;
}

std::unique_ptr<backend> make_backend(const backend_options& opts) {
  if (opts.threads < 0) throw input_error("--threads must be >= 0 (0 = all cores)");
  if (!opts.gpus.empty() && opts.name != "cuda" && opts.name != "auto")
    throw input_error("--gpus applies to the cuda backend, not '" + opts.name + "'");
  if (!opts.simd_arch.empty() && opts.name != "simd" && opts.name != "auto")
    throw input_error("--simd-arch applies to the simd backend, not '" + opts.name + "'");
  if (opts.name == "scalar") return make_scalar_backend(opts.threads);
  // --gpus asks for the CUDA backend: without a GPU that is an error, not a quiet CPU run.
  if (opts.name == "cuda" ||
      (opts.name == "auto" && opts.simd_arch.empty() && (!opts.gpus.empty() || !cuda_devices().empty())))
    return make_cuda_backend(opts.gpus, opts.cuda_chunk, opts.cuda_piece);
  if (opts.name == "auto" || opts.name == "simd") {
    if (auto b = make_simd_backend(opts.threads, opts.simd_arch)) return b;
    if (opts.name == "simd") throw input_error("no SIMD instruction set of this build runs on this CPU");
    return make_scalar_backend(opts.threads);
  }
  throw input_error("unknown backend '" + opts.name + "' (known: auto, scalar, simd, cuda)");
}

}  // namespace rotorsweep
