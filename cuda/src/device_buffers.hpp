// Device memory of one GPU for one precision, grown on demand and kept between calls.
#pragma once

#include <cuda_runtime.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "cuda_check.hpp"
#include "rotorsweep/lane_fields.hpp"

namespace rotorsweep::cuda {

template <class T>
struct device_buffers {
  std::size_t lanes = 0;
  int sections = -1;
  std::size_t table_n = 0;
  T* values = nullptr;       // [value_rows][lanes]
  double* counts = nullptr;  // [count_rows][lanes]
  unsigned char* flag = nullptr;
  T* sections_data = nullptr;  // [lanes][sections][4]
  T* table = nullptr;
  // The coefficients on the device: whose (the ensemble's coeff_version tag) and which lanes.
  std::uint64_t coeff_tag = 0;
  std::size_t coeff_first = 0, coeff_lanes = 0;

  void release() {
    cudaFree(values);
    cudaFree(counts);
    cudaFree(flag);
    cudaFree(sections_data);
    cudaFree(table);
    *this = device_buffers{};
  }
  // Keeps a buffer of at least n lanes with s sections; reallocates to exactly n otherwise.
  void ensure(std::size_t n, int s, std::size_t tn) {
    if (n > lanes || s != sections) {
      release();
      check(cudaMalloc(&values, sizeof(T) * value_rows * n), "cudaMalloc(values)");
      check(cudaMalloc(&counts, sizeof(double) * count_rows * n), "cudaMalloc(counts)");
      check(cudaMalloc(&flag, n), "cudaMalloc(flag)");
      check(cudaMalloc(&sections_data, sizeof(T) * 4 * std::max(1, s) * n), "cudaMalloc(sections)");
      lanes = n;
      sections = s;
    }
    if (tn > table_n) {
      cudaFree(table);
      table = nullptr;
      check(cudaMalloc(&table, sizeof(T) * tn), "cudaMalloc(table)");
      table_n = tn;
    }
  }
  static std::size_t bytes_per_lane(int s) {
    return sizeof(T) * (value_rows + 4 * std::max(1, s)) + count_rows * sizeof(double) + 1;
  }
};

}  // namespace rotorsweep::cuda
