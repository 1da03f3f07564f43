/// \file
/// Writers: atomic files, NPY (version 1.0, little-endian, C order) and a folder check.
/// Writers know nothing of backends.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <vector>

namespace rotorsweep {

/// A file written aside (`NAME.part`) and renamed into place by commit(); destroyed
/// uncommitted, it removes the partial file. A killed run never leaves a file that looks
/// complete.
class atomic_file {
 public:
  explicit atomic_file(std::filesystem::path target);
  ~atomic_file();
  atomic_file(const atomic_file&) = delete;
  atomic_file& operator=(const atomic_file&) = delete;
  std::ofstream& stream() { return out_; }
  /// Flushes, syncs and renames; throws std::runtime_error on an I/O failure.
  void commit();

 private:
  std::filesystem::path target_, temp_;
  std::ofstream out_;
  bool done_ = false;
};

/// Writes bytes to `path` atomically.
void write_file_atomic(const std::filesystem::path& path, const std::string& bytes);

/// NPY element types written by rotorsweep.
enum class npy_dtype { f8, f4, u1, i4 };

/// The NPY 1.0 header (magic, version, length, dict padded to 64 bytes) for a C-order array.
std::string npy_header(npy_dtype dtype, const std::vector<std::int64_t>& shape);

/// Writes doubles as float64 (f8) or float32 (f4), or whole numbers held in doubles as int32
/// (i4) or uint8 (u1), atomically.
void write_npy(const std::filesystem::path& path, std::span<const double> data,
               const std::vector<std::int64_t>& shape, npy_dtype dtype = npy_dtype::f8);
/// An NPY array read back as doubles (any dtype rotorsweep writes), with its shape.
struct npy_array {
  std::vector<double> data;
  std::vector<std::int64_t> shape;
};
/// Reads an NPY 1.0 file of rotorsweep's (little-endian f8, f4, i4 or u1, C order); throws
/// std::runtime_error naming the file if it is not one.
npy_array read_npy(const std::filesystem::path& path);

/// Writes bytes as uint8, atomically.
void write_npy(const std::filesystem::path& path, std::span<const std::uint8_t> data,
               const std::vector<std::int64_t>& shape);

/// Writes 32-bit integers as int32, atomically.
void write_npy(const std::filesystem::path& path, std::span<const std::int32_t> data,
               const std::vector<std::int64_t>& shape);

/// An array file format: how a named array of a run is written. Every array a run writes goes
/// through write_array, which writes it in each format of array_formats() (NPY): a format is
/// its writer and its row there.
struct array_format {
  const char* name;
  const char* extension;
  void (*write)(const std::filesystem::path& file, std::span<const double> data,
                const std::vector<std::int64_t>& shape, npy_dtype type);
};
const std::vector<array_format>& array_formats();

/// dir/stem.<extension> for every array format.
void write_array(const std::filesystem::path& dir, const std::string& stem, std::span<const double> data,
                 const std::vector<std::int64_t>& shape, npy_dtype type = npy_dtype::f8);

/// Creates `dir` if needed and proves it writable; input_error otherwise.
/// The first `dim` of every 4 values: a plain model's state out of the lanes' four rows.
std::vector<double> state_columns(std::span<const double> rows_of_4, int dim);

void ensure_writable_dir(const std::filesystem::path& dir);

}  // namespace rotorsweep
