/// \file
/// The composition root: registers every backend this build has (scalar, simd, cuda).
#pragma once

namespace rotorsweep {

/// Registers the built-in backends once; later calls do nothing.
void register_builtin_backends();

}  // namespace rotorsweep
