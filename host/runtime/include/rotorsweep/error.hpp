/// \file
/// Errors that mean "the user asked for something invalid": reported as one line on stderr
/// and exit status 2, before any integration starts.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace rotorsweep {

/// A setting's name inside an input_error message: field("steps_per_rev"). The library names
/// fields; what() spells them as such (steps_per_rev), and the CLI as its flags
/// (--steps-per-rev), so that each caller reads the names it was given.
inline std::string field(std::string_view name) {
  std::string s(1, '\037');
  s.append(name);
  s.push_back('\037');
  return s;
}

/// Invalid input (unknown name, bad value, unwritable folder, ...). The message is one line.
class input_error : public std::runtime_error {
 public:
  explicit input_error(const std::string& message)
      : std::runtime_error(render(message, false)), message_(message) {}
  /// The message as written, fields marked.
  const std::string& message() const { return message_; }
  /// The message with its fields as flags: --steps-per-rev.
  std::string with_flags() const { return render(message_, true); }
  /// `message` with every field(...) as its name, or as a flag.
  static std::string render(const std::string& message, bool flags) {
    std::string out;
    bool in_field = false;
    for (char c : message) {
      if (c == '\037') {
        in_field = !in_field;
        if (in_field && flags) out += "--";
        continue;
      }
      out += in_field && flags && c == '_' ? '-' : c;
    }
    return out;
  }

 private:
  std::string message_;
};

}  // namespace rotorsweep
