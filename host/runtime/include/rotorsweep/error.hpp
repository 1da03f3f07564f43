/// \file
/// Errors that mean "the user asked for something invalid": reported as one line on stderr
/// and exit status 2, before any integration starts.
#pragma once

#include <stdexcept>
#include <string>

namespace rotorsweep {

/// Invalid input (unknown name, bad value, unwritable folder, ...). The message is one line.
class input_error : public std::runtime_error {
 public:
  explicit input_error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace rotorsweep
