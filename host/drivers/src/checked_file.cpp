#include "checked_file.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string_view>

#include "job_identity.hpp"
#include "rotorsweep/output.hpp"

namespace rotorsweep::detail {

void write_checked(const std::filesystem::path& path, const std::string& body) {
  const std::uint64_t sum = fnv1a(body);
  atomic_file f(path);
  f.stream().write(body.data(), static_cast<std::streamsize>(body.size()));
  f.stream().write(reinterpret_cast<const char*>(&sum), sizeof sum);
  f.commit();
}

const char* read_checked(const std::filesystem::path& path, std::size_t size, std::string& body) {
  std::error_code ec;
  const auto actual = std::filesystem::file_size(path, ec);
  if (ec || actual != size || size < sizeof(std::uint64_t)) return "its size is not this job's";
  body.assign(size, '\0');
  std::ifstream in(path, std::ios::binary);
  in.read(body.data(), static_cast<std::streamsize>(size));
  if (!in) return "it cannot be read";
  std::uint64_t sum = 0;
  std::memcpy(&sum, body.data() + size - sizeof sum, sizeof sum);
  body.resize(size - sizeof sum);
  if (sum != fnv1a(body)) return "it fails its checksum";
  return nullptr;
}

}  // namespace rotorsweep::detail
