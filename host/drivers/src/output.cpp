#include "rotorsweep/output.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include "rotorsweep/error.hpp"

namespace rotorsweep {

atomic_file::atomic_file(std::filesystem::path target)
    : target_(std::move(target)), temp_(target_.string() + ".part") {
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot write " + temp_.string() + ": " + std::strerror(errno));
}

atomic_file::~atomic_file() {
  if (!done_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void atomic_file::commit() {
  out_.flush();
  if (!out_) throw std::runtime_error("write failed: " + temp_.string());
  out_.close();
  // fsync so that a rename never exposes a file whose bytes are not on disk yet.
  const int fd = ::open(temp_.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  std::filesystem::rename(temp_, target_);
  done_ = true;
}

void write_file_atomic(const std::filesystem::path& path, const std::string& bytes) {
  atomic_file f(path);
  f.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  f.commit();
}

std::string npy_header(npy_dtype dtype, const std::vector<std::int64_t>& shape) {
  const char* descr = dtype == npy_dtype::f8   ? "<f8"
                      : dtype == npy_dtype::f4 ? "<f4"
                      : dtype == npy_dtype::u1 ? "|u1"
                                               : "<i4";
  std::string dict = "{'descr': '";
  dict += descr;
  dict += "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    dict += std::to_string(shape[i]);
    if (shape.size() == 1 || i + 1 < shape.size()) dict += ",";
    if (i + 1 < shape.size()) dict += " ";
  }
  dict += "), }";
  const std::size_t prefix = 10;  // magic (6) + version (2) + header length (2)
  std::size_t total = prefix + dict.size() + 1;
  const std::size_t pad = (64 - total % 64) % 64;
  dict.append(pad, ' ');
  dict += '\n';
  const auto len = static_cast<std::uint16_t>(dict.size());
  std::string h = "\x93NUMPY";
  h += '\x01';
  h += '\x00';
  h += static_cast<char>(len & 0xff);
  h += static_cast<char>(len >> 8);
  return h + dict;
}

namespace {
std::int64_t elements(const std::vector<std::int64_t>& shape) {
  std::int64_t n = 1;
  for (auto s : shape) n *= s;
  return n;
}
}  // namespace

namespace {
template <class E>
void write_npy_raw(const std::filesystem::path& path, std::span<const E> data,
                   const std::vector<std::int64_t>& shape, npy_dtype dtype) {
  if (elements(shape) != static_cast<std::int64_t>(data.size()))
    throw std::logic_error("write_npy: shape does not match data for " + path.string());
  atomic_file f(path);
  const std::string h = npy_header(dtype, shape);
  f.stream().write(h.data(), static_cast<std::streamsize>(h.size()));
  f.stream().write(reinterpret_cast<const char*>(data.data()),
                   static_cast<std::streamsize>(data.size() * sizeof(E)));
  f.commit();
}
}  // namespace

void write_npy(const std::filesystem::path& path, std::span<const double> data,
               const std::vector<std::int64_t>& shape, npy_dtype dtype) {
  // x86-64 and aarch64 Linux are little-endian, as NPY '<' requires.
  if (dtype == npy_dtype::f8) {
    write_npy_raw(path, data, shape, dtype);
  } else if (dtype == npy_dtype::f4) {
    const std::vector<float> tmp(data.begin(), data.end());
    write_npy_raw(path, std::span<const float>(tmp), shape, dtype);
  } else if (dtype == npy_dtype::i4) {
    // Whole numbers held exactly in double (periods, counts).
    std::vector<std::int32_t> tmp(data.size());
    std::transform(data.begin(), data.end(), tmp.begin(),
                   [](double v) { return static_cast<std::int32_t>(v); });
    write_npy_raw(path, std::span<const std::int32_t>(tmp), shape, dtype);
  } else {
    std::vector<std::uint8_t> tmp(data.size());
    std::transform(data.begin(), data.end(), tmp.begin(),
                   [](double v) { return static_cast<std::uint8_t>(v); });
    write_npy_raw(path, std::span<const std::uint8_t>(tmp), shape, dtype);
  }
}

const std::vector<array_format>& array_formats() {
  static const std::vector<array_format> formats{{"npy", ".npy", &write_npy}};
  return formats;
}

void write_array(const std::filesystem::path& dir, const std::string& stem, std::span<const double> data,
                 const std::vector<std::int64_t>& shape, npy_dtype type) {
  for (const auto& f : array_formats()) f.write(dir / (stem + f.extension), data, shape, type);
}

void write_npy(const std::filesystem::path& path, std::span<const std::uint8_t> data,
               const std::vector<std::int64_t>& shape) {
  write_npy_raw(path, data, shape, npy_dtype::u1);
}

void write_npy(const std::filesystem::path& path, std::span<const std::int32_t> data,
               const std::vector<std::int64_t>& shape) {
  write_npy_raw(path, data, shape, npy_dtype::i4);
}

void ensure_writable_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    throw input_error(field("out") + " " + dir.string() + " exists and is not a directory");
  std::filesystem::create_directories(dir, ec);
  if (ec) throw input_error("cannot create output directory " + dir.string() + ": " + ec.message());
  const auto probe = dir / (".rotorsweep-write-test." + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0)
    throw input_error("output directory " + dir.string() + " is not writable: " + std::strerror(errno));
  ::close(fd);
  std::filesystem::remove(probe, ec);
}

namespace {
template <class E>
void append_as_doubles(std::ifstream& in, std::vector<double>& out, std::int64_t n) {
  std::vector<E> raw(static_cast<std::size_t>(n));
  in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size() * sizeof(E)));
  if (!in) throw std::runtime_error("short");
  out.assign(raw.begin(), raw.end());
}
}  // namespace

npy_array read_npy(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  auto bad = [&](const std::string& why) {
    return std::runtime_error(path.string() + ": not an NPY file of rotorsweep's (" + why + ")");
  };
  if (!in) throw std::runtime_error(path.string() + ": cannot be read");
  char pre[10];
  in.read(pre, 10);
  if (!in || std::string(pre, 6) != "\x93NUMPY" || pre[6] != 1) throw bad("no NPY 1.0 magic");
  const std::size_t len = std::uint8_t(pre[8]) | (std::size_t(std::uint8_t(pre[9])) << 8);
  std::string dict(len, ' ');
  in.read(dict.data(), static_cast<std::streamsize>(len));
  if (!in || dict.find("'fortran_order': False") == std::string::npos) throw bad("header");
  npy_array a;
  const auto open = dict.find("'shape': ("), close = dict.find(')', open);
  if (open == std::string::npos || close == std::string::npos) throw bad("no shape");
  std::string dims = dict.substr(open + 10, close - open - 10);
  for (std::size_t at = 0; at < dims.size();) {
    const auto comma = dims.find(',', at);
    const std::string item = dims.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    if (item.find_first_not_of(' ') != std::string::npos) a.shape.push_back(std::stoll(item));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  const std::int64_t n = elements(a.shape);
  int kind = -1;
  const char* names[] = {"'<f8'", "'<f4'", "'<i4'", "'|u1'"};
  for (int k = 0; k < 4; ++k)
    if (dict.find(names[k]) != std::string::npos) kind = k;
  if (kind < 0) throw bad("dtype");
  try {
    if (kind == 0) append_as_doubles<double>(in, a.data, n);
    if (kind == 1) append_as_doubles<float>(in, a.data, n);
    if (kind == 2) append_as_doubles<std::int32_t>(in, a.data, n);
    if (kind == 3) append_as_doubles<std::uint8_t>(in, a.data, n);
  } catch (const std::runtime_error&) {
    throw bad("shorter than its shape");
  }
  return a;
}

std::vector<double> state_columns(std::span<const double> v, int dim) {
  if (dim == 4) return {v.begin(), v.end()};
  std::vector<double> out;
  out.reserve(v.size() / 4 * dim);
  for (std::size_t i = 0; i + 4 <= v.size(); i += 4)
    out.insert(out.end(), v.begin() + i, v.begin() + i + dim);
  return out;
}

}  // namespace rotorsweep
