#include "rotorsweep/backend.hpp"

#include <string>
#include <thread>

#include "rotorsweep/error.hpp"
#include "rotorsweep/kernels/rotor/trig.hpp"

namespace rotorsweep {

void check_table_fits(const backend& be, int steps_per_rev, int blades) {
  const std::int64_t values = kernels::table_values(steps_per_rev, blades);
  if (values > be.max_table_values())
    throw input_error(field("steps_per_rev") + " " + std::to_string(steps_per_rev) + " with " +
                      std::to_string(blades) + " blades needs a trig table of " + std::to_string(values) +
                      " values; the " + be.name() + " backend takes at most " +
                      std::to_string(be.max_table_values()) +
                      ": use fewer steps per revolution or blades, or another backend");
}

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hc = std::thread::hardware_concurrency();
  return hc == 0 ? 1 : static_cast<int>(hc);
}

}  // namespace rotorsweep
