cmake_minimum_required(VERSION 3.20)
project(rotorsweep VERSION 0.1.0 DESCRIPTION "Ensemble integrator for bladed Jeffcott rotor sweeps" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROTORSWEEP_ENABLE_TESTS "Build the GoogleTest suite" ON)
option(ROTORSWEEP_ENABLE_BENCH "Build the Google Benchmark programs" ON)
# CUDA defaults to ON where CMake finds a CUDA compiler; the project builds either way.
include(CheckLanguage)
check_language(CUDA)
if(CMAKE_CUDA_COMPILER)
  set(ROTORSWEEP_CUDA_DEFAULT ON)
else()
  set(ROTORSWEEP_CUDA_DEFAULT OFF)
endif()
option(ROTORSWEEP_ENABLE_CUDA "Build the CUDA backend" ${ROTORSWEEP_CUDA_DEFAULT})
# Float kernels on the GPU with nvcc's fast division and square root (--prec-div=false
# --prec-sqrt=false: within 2 ulp instead of correctly rounded; double is unaffected): float
# plain 1.13x, twin 1.09x, tangent 1.17x on an H200; the whole suite passes with it on an
# H100. With it, subnormal floats flush to zero (-ftz=true), which drops the rescaling around
# every fast square root and division: plain 1.06x more on an H200, the same bytes in the
# bifurcation diagram (a float of the model never comes near 1e-38; bench/RESULTS.md).
option(ROTORSWEEP_ENABLE_CUDA_FAST_FLOAT "CUDA float kernels with fast division and square root" ON)
# H100, 1M lanes, against lockstep (0): double plain 1.48x, twin 1.36x, tangent 1.35x; float
# 1.27x, 1.17x, 1.18x; 4 ran 2-8 % faster than 8 and 16 (bench/RESULTS.md).
set(ROTORSWEEP_CUDA_BATCH "4" CACHE STRING "CUDA warps: threads that take the RK4 stages together (0: lockstep)")
if(NOT ROTORSWEEP_CUDA_BATCH MATCHES "^[0-9]+$")
  message(FATAL_ERROR "ROTORSWEEP_CUDA_BATCH must be a whole number of threads (0: lockstep), not '${ROTORSWEEP_CUDA_BATCH}'")
endif()
# Pooled lanes for the plain CUDA kernels (kernels/lane_pool.hpp): a block's lanes in shared
# memory handed to its threads as work items. More threads per warp do useful work, but the
# block's barriers cost more than that gains: float 0.93x, double 0.82x of the batched warps
# on an H100 (bench/RESULTS.md). For experiments.
option(ROTORSWEEP_ENABLE_CUDA_POOL "CUDA plain kernels with a block's lanes pooled in shared memory" OFF)
option(ROTORSWEEP_ENABLE_MPI "Build MPI partitioning" OFF)
option(ROTORSWEEP_ENABLE_PYTHON "Build the Python module" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# GCC contracts a * b + c into FMA even in ISO mode where the target has FMA (the AVX2 and
# AVX-512 translation units, nvcc by default): 11% of the AVX2 map's speed. The scalar
# reference has no FMA, so backends agree to rounding, not bit for bit (the tests' bounds).
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Threads REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(xsimd REQUIRED)
# Debian's xsimd target names the optional xtl as a link dependency; xsimd is header-only, so
# take its headers alone.
get_target_property(ROTORSWEEP_XSIMD_INCLUDE xsimd INTERFACE_INCLUDE_DIRECTORIES)
add_library(rotorsweep_xsimd INTERFACE)
target_include_directories(rotorsweep_xsimd SYSTEM INTERFACE ${ROTORSWEEP_XSIMD_INCLUDE})

add_library(rotorsweep_warnings INTERFACE)
target_compile_options(rotorsweep_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unknown-pragmas)
# sqrt never sets errno here; the results are unchanged, the calls become instructions.
add_library(rotorsweep_math INTERFACE)
target_compile_options(rotorsweep_math INTERFACE -fno-math-errno)
add_library(rotorsweep::math ALIAS rotorsweep_math)
add_library(rotorsweep::warnings ALIAS rotorsweep_warnings)

configure_file(host/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/rotorsweep/version.hpp @ONLY)

# kernels: header-only maths, written once for every T.
add_library(rotorsweep_kernels INTERFACE)
target_include_directories(rotorsweep_kernels INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/kernels/include)
add_library(rotorsweep::kernels ALIAS rotorsweep_kernels)

# host: specs, ensembles, the scalar reference backend, drivers, writers.
add_library(rotorsweep_host STATIC
  host/src/params.cpp
  host/src/sweep.cpp
  host/src/ensemble.cpp
  host/src/backend.cpp
  host/src/scalar_backend.cpp
  host/src/bifurcation.cpp
  host/src/output.cpp
  host/src/image.cpp
  host/src/plot.cpp
  host/src/meta.cpp
  host/src/config_file.cpp
  host/src/analysis.cpp
  host/src/map.cpp
  host/src/colormap.cpp)
target_include_directories(rotorsweep_host
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/host/include
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rotorsweep_host
  PUBLIC rotorsweep::kernels Threads::Threads
  PRIVATE rotorsweep::warnings rotorsweep::math PNG::PNG nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
add_library(rotorsweep::host ALIAS rotorsweep_host)

# simd: kernels/ on xsimd batches; one object library per instruction set, each with its own
# flags, behind a dispatcher compiled for the baseline.
add_library(rotorsweep_simd STATIC simd/simd_backend.cpp)
target_include_directories(rotorsweep_simd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/simd/include)
target_link_libraries(rotorsweep_simd PUBLIC rotorsweep::host PRIVATE rotorsweep_xsimd rotorsweep::warnings rotorsweep::math)
add_library(rotorsweep::simd ALIAS rotorsweep_simd)
function(rotorsweep_simd_arch arch define)
  add_library(rotorsweep_simd_${arch} OBJECT simd/simd_${arch}.cpp)
  target_compile_options(rotorsweep_simd_${arch} PRIVATE ${ARGN})
  target_link_libraries(rotorsweep_simd_${arch} PRIVATE rotorsweep::host rotorsweep_xsimd rotorsweep::warnings rotorsweep::math)
  target_sources(rotorsweep_simd PRIVATE $<TARGET_OBJECTS:rotorsweep_simd_${arch}>)
  target_compile_definitions(rotorsweep_simd PRIVATE ${define})
endfunction()
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  rotorsweep_simd_arch(sse4_2 ROTORSWEEP_SIMD_SSE4_2 -msse4.2)
  rotorsweep_simd_arch(avx2 ROTORSWEEP_SIMD_AVX2 -mavx2 -mfma)
  # GCC 12 warns inside its own avx512fintrin.h (_mm512_sqrt_pd, _mm512_max_pd: their
  # _mm512_undefined operand); not our code.
  rotorsweep_simd_arch(avx512f ROTORSWEEP_SIMD_AVX512F -mavx512f -Wno-maybe-uninitialized -Wno-uninitialized)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  rotorsweep_simd_arch(neon64 ROTORSWEEP_SIMD_NEON64)
endif()

# cuda: kernels/ compiled by nvcc; without CUDA a stub with the same interface and no devices.
if(ROTORSWEEP_ENABLE_CUDA)
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    set(CMAKE_CUDA_ARCHITECTURES 80 90)  # A100, H100/H200
  endif()
  enable_language(CUDA)
  # CMake 3.25 does not know nvcc 13's C++20 flag; tell it (the host headers use C++20).
  if(NOT CMAKE_CUDA20_STANDARD_COMPILE_OPTION)
    set(CMAKE_CUDA20_STANDARD_COMPILE_OPTION "-std=c++20")
    set(CMAKE_CUDA20_EXTENSION_COMPILE_OPTION "-std=c++20")
  endif()
  find_package(CUDAToolkit REQUIRED)
  add_library(rotorsweep_cuda STATIC cuda/cuda_backend.cu cuda/cuda_baseline.cu)
  set_target_properties(rotorsweep_cuda PROPERTIES CUDA_STANDARD 20 CUDA_STANDARD_REQUIRED ON)
  target_compile_options(rotorsweep_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-Xcompiler=-Wall,-Wextra>)
  if(ROTORSWEEP_ENABLE_CUDA_FAST_FLOAT)
    # H200, 1M lanes: float plain 1.13x, twin 1.09x, tangent 1.17x; -ftz=true 1.06x more.
    target_compile_options(rotorsweep_cuda PRIVATE
                           $<$<COMPILE_LANGUAGE:CUDA>:--prec-div=false --prec-sqrt=false -ftz=true>)
    target_compile_definitions(rotorsweep_cuda PRIVATE ROTORSWEEP_CUDA_FAST_FLOAT=1)
  endif()
  # Batched warps (kernels/warp_batch.hpp); 0 builds the lockstep kernels.
  target_compile_definitions(rotorsweep_cuda PRIVATE ROTORSWEEP_CUDA_BATCH=${ROTORSWEEP_CUDA_BATCH})
  if(ROTORSWEEP_ENABLE_CUDA_POOL)
    target_compile_definitions(rotorsweep_cuda PRIVATE ROTORSWEEP_CUDA_POOL=1)
  endif()
  target_link_libraries(rotorsweep_cuda PUBLIC rotorsweep::host PRIVATE CUDA::cudart_static)
else()
  add_library(rotorsweep_cuda STATIC cuda/cuda_stub.cpp)
  target_link_libraries(rotorsweep_cuda PUBLIC rotorsweep::host PRIVATE rotorsweep::warnings)
endif()
target_include_directories(rotorsweep_cuda PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cuda/include)
add_library(rotorsweep::cuda ALIAS rotorsweep_cuda)

# backends: the registry that knows every backend (make_backend, available_backends).
add_library(rotorsweep_backends STATIC host/src/registry.cpp host/src/throughput.cpp)
target_link_libraries(rotorsweep_backends PUBLIC rotorsweep::host rotorsweep::simd rotorsweep::cuda PRIVATE rotorsweep::warnings nlohmann_json::nlohmann_json)
add_library(rotorsweep::backends ALIAS rotorsweep_backends)

add_executable(rotorsweep tools/rotorsweep.cpp)
target_link_libraries(rotorsweep PRIVATE rotorsweep::backends rotorsweep::warnings CLI11::CLI11)

if(ROTORSWEEP_ENABLE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROTORSWEEP_ENABLE_BENCH)
  add_subdirectory(bench)
endif()
