// The fixture of every test written once and run for each backend present.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <ostream>

#include "rotorsweep/backend.hpp"

namespace rotorsweep {
// gtest prints the parameter with its label instead of raw bytes.
inline void PrintTo(const backend_variant& v, std::ostream* os) { *os << v.label; }
}  // namespace rotorsweep

namespace rotorsweep::testing {

// TEST_P fixtures derive from this and are instantiated over backend_variants().
class backend_fixture : public ::testing::TestWithParam<backend_variant> {
 protected:
  // The variant's backend with `threads` CPU threads (0 = all).
  std::unique_ptr<backend> make(int threads = 0) {
    auto o = GetParam().options;
    o.threads = threads;
    return make_backend(o);
  }
};

// The test-name suffix: the variant's label.
inline std::string variant_label(const ::testing::TestParamInfo<backend_variant>& info) {
  return info.param.label;
}

}  // namespace rotorsweep::testing
