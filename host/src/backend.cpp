#include "rotorsweep/backend.hpp"

#include <thread>

namespace rotorsweep {

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hc = std::thread::hardware_concurrency();
  return hc == 0 ? 1 : static_cast<int>(hc);
}

}  // namespace rotorsweep
