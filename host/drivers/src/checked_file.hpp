// Files that end with the FNV-1a checksum of their bytes (map tiles, sweep parts), so that a
// changed byte anywhere is found before the file is reused. Internal to host/.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace rotorsweep::detail {

// Writes body and its checksum to path, aside and then renamed.
void write_checked(const std::filesystem::path& path, const std::string& body);

// Reads a checked file that should hold `size` bytes, checksum included, into body (without
// the checksum). Returns nullptr, or why the file cannot be used.
const char* read_checked(const std::filesystem::path& path, std::size_t size, std::string& body);

}  // namespace rotorsweep::detail
