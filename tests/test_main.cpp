// The suite's main: the built-in backends registered before any test asks for one.
#include <gtest/gtest.h>

#include "rotorsweep/builtin_backends.hpp"

int main(int argc, char** argv) {
  rotorsweep::register_builtin_backends();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
