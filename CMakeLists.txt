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
  set(ROTORSWEEP_HAVE_NVCC ON)
else()
  set(ROTORSWEEP_HAVE_NVCC OFF)
endif()
option(ROTORSWEEP_ENABLE_CUDA "Build the CUDA backend" ${ROTORSWEEP_HAVE_NVCC})
# Float kernels on the GPU with nvcc's fast division and square root, within 2 ulp instead of
# correctly rounded, subnormals flushed to zero; double is unaffected (docs/performance.md).
option(ROTORSWEEP_ENABLE_CUDA_FAST_FLOAT "CUDA float kernels with fast division and square root" ON)
# The SIMD instruction sets compiled: by default the best one this machine runs (the one the
# dispatcher would pick), so a build from source spends no time on code its CPU never runs;
# ON compiles every one, for binaries that move between machines and for CI's coverage.
option(ROTORSWEEP_ENABLE_ALL_SIMD_ISAS "Compile every SIMD instruction set, not only those this CPU runs" OFF)
# MPI (mpirun -np R rotorsweep map ...: tiles handed to ranks), where an MPI library is found.
option(ROTORSWEEP_ENABLE_MPI "Share maps among MPI ranks (where MPI is found)" ON)
# AddressSanitizer and UndefinedBehaviorSanitizer over everything built (CI runs the suite so);
# nvcc does not take them, so CUDA must be off.
option(ROTORSWEEP_ENABLE_SANITIZERS "Build with AddressSanitizer and UBSan (CUDA off)" OFF)
if(ROTORSWEEP_ENABLE_SANITIZERS)
  if(ROTORSWEEP_ENABLE_CUDA)
    message(FATAL_ERROR "ROTORSWEEP_ENABLE_SANITIZERS needs -DROTORSWEEP_ENABLE_CUDA=OFF")
  endif()
  # -O1 throughout (after the build type's -O3): the instrumented kernels compile in a
  # fraction of the time and the suite still runs in minutes.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1)
  add_link_options(-fsanitize=address,undefined)
endif()
option(ROTORSWEEP_ENABLE_PYTHON "Build the Python module (pip install . sets it)" OFF)
if(ROTORSWEEP_ENABLE_PYTHON)
  # The libraries go into a shared extension module.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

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
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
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
# The integration (kernels/ in the backends) builds at -O3; the code around it (runtime,
# drivers, CLI, tests: setup, analysis, files, messages) does no hot arithmetic and builds at
# -O1, which halves its compile time. Its arithmetic is the same at either level.
add_library(rotorsweep_light INTERFACE)
target_compile_options(rotorsweep_light INTERFACE $<$<CONFIG:Release>:-O1>)
add_library(rotorsweep::light ALIAS rotorsweep_light)
add_library(rotorsweep::warnings ALIAS rotorsweep_warnings)

configure_file(host/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/rotorsweep/version.hpp @ONLY)

# kernels: header-only maths, written once for every T: core/ (no model, no backend) and
# rotor/ (the bladed rotor).
add_library(rotorsweep_kernels INTERFACE)
target_include_directories(rotorsweep_kernels INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/kernels/include
                                                     ${CMAKE_CURRENT_SOURCE_DIR}/examples/models)
add_library(rotorsweep::kernels ALIAS rotorsweep_kernels)

# runtime: ensembles, the backend interface and its registry.
add_library(rotorsweep_runtime STATIC host/runtime/src/ensemble.cpp host/runtime/src/backend.cpp
                                      host/runtime/src/models.cpp
                                      host/runtime/src/registry.cpp)
target_include_directories(rotorsweep_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/host/runtime/include)
target_link_libraries(rotorsweep_runtime PUBLIC rotorsweep::kernels Threads::Threads
                      PRIVATE rotorsweep::warnings rotorsweep::math rotorsweep::light)
add_library(rotorsweep::runtime ALIAS rotorsweep_runtime)

# cpu: the scalar reference and the SIMD backend on xsimd batches; one object library per
# instruction set, each with its own flags, behind a dispatcher compiled for the baseline.
add_library(rotorsweep_cpu STATIC simd/scalar_backend.cpp simd/simd_backend.cpp)
target_include_directories(rotorsweep_cpu PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/simd/include
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/simd)
target_link_libraries(rotorsweep_cpu PUBLIC rotorsweep::runtime PRIVATE rotorsweep_xsimd rotorsweep::warnings rotorsweep::math)
add_library(rotorsweep::cpu ALIAS rotorsweep_cpu)
set(ROTORSWEEP_SIMD_ISA_LIST "")
function(rotorsweep_simd_arch arch cpuid)
  add_library(rotorsweep_simd_${arch} OBJECT simd/simd_${arch}.cpp)
  target_compile_options(rotorsweep_simd_${arch} PRIVATE ${ARGN})
  target_link_libraries(rotorsweep_simd_${arch} PRIVATE rotorsweep::runtime rotorsweep_xsimd rotorsweep::warnings rotorsweep::math)
  target_sources(rotorsweep_cpu PRIVATE $<TARGET_OBJECTS:rotorsweep_simd_${arch}>)
  if(ROTORSWEEP_SIMD_ISA_LIST)
    set(sep ", ")
  endif()
  set(ROTORSWEEP_SIMD_ISA_LIST "${ROTORSWEEP_SIMD_ISA_LIST}${sep}candidate{&simd::table_${arch}, ${cpuid}}" PARENT_SCOPE)
endfunction()
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  include(CheckCXXSourceRuns)
  function(rotorsweep_cpu_runs feature result)
    if(ROTORSWEEP_ENABLE_ALL_SIMD_ISAS OR CMAKE_CROSSCOMPILING)
      set(${result} ON PARENT_SCOPE)
      return()
    endif()
    check_cxx_source_runs("int main() { return ${feature} ? 0 : 1; }" ROTORSWEEP_CPU_${result})
    set(${result} ${ROTORSWEEP_CPU_${result}} PARENT_SCOPE)
  endfunction()
  rotorsweep_cpu_runs("__builtin_cpu_supports(\"avx512f\")" avx512f)
  rotorsweep_cpu_runs("__builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\")" avx2)
  set(all ${ROTORSWEEP_ENABLE_ALL_SIMD_ISAS})
  if(avx512f)
    # GCC 12 warns inside its own avx512fintrin.h (_mm512_sqrt_pd, _mm512_max_pd: their
    # _mm512_undefined operand); not our code.
    rotorsweep_simd_arch(avx512f "a.avx512f != 0" -mavx512f -Wno-maybe-uninitialized -Wno-uninitialized)
  endif()
  if(avx2 AND (all OR NOT avx512f))
    rotorsweep_simd_arch(avx2 "a.fma3_avx2 != 0" -mavx2 -mfma)
  endif()
  if(all OR NOT avx2)
    rotorsweep_simd_arch(sse4_2 "a.sse4_2 != 0" -msse4.2)
  endif()
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  rotorsweep_simd_arch(neon64 "a.neon64 != 0")
endif()
configure_file(simd/simd_isas.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/simd/simd_isas.hpp @ONLY)

# cuda: the kernels compiled by nvcc, one unit per precision and Lyapunov mode so that they
# compile in parallel; the backend's host code by the C++ compiler. Without CUDA a stub with
# the same interface and no devices. The launch plan is pure host code, built either way
# for its tests.
add_library(rotorsweep_cuda_plan STATIC cuda/src/launch_plan.cpp)
target_include_directories(rotorsweep_cuda_plan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cuda)
target_link_libraries(rotorsweep_cuda_plan PUBLIC rotorsweep::runtime PRIVATE rotorsweep::warnings rotorsweep::light)
if(ROTORSWEEP_ENABLE_CUDA)
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    # The GPUs of this machine, or the H100/H200 where it has none.
    execute_process(COMMAND nvidia-smi --query-gpu=compute_cap --format=csv,noheader
                    OUTPUT_VARIABLE ROTORSWEEP_GPU_CAPS RESULT_VARIABLE ROTORSWEEP_SMI_RC ERROR_QUIET)
    string(REPLACE "." "" ROTORSWEEP_GPU_CAPS "${ROTORSWEEP_GPU_CAPS}")
    string(REGEX MATCHALL "[0-9]+" ROTORSWEEP_GPU_CAPS "${ROTORSWEEP_GPU_CAPS}")
    list(REMOVE_DUPLICATES ROTORSWEEP_GPU_CAPS)
    if(ROTORSWEEP_SMI_RC EQUAL 0 AND ROTORSWEEP_GPU_CAPS)
      set(CMAKE_CUDA_ARCHITECTURES ${ROTORSWEEP_GPU_CAPS})
    else()
      set(CMAKE_CUDA_ARCHITECTURES 90)
    endif()
    message(STATUS "rotorsweep: CUDA kernels for sm_${CMAKE_CUDA_ARCHITECTURES} "
                   "(-DCMAKE_CUDA_ARCHITECTURES=\"80;90\" adds the A100)")
  endif()
  enable_language(CUDA)
  # CMake 3.25 does not know nvcc 13's C++20 flag; tell it (the host headers use C++20).
  if(NOT CMAKE_CUDA20_STANDARD_COMPILE_OPTION)
    set(CMAKE_CUDA20_STANDARD_COMPILE_OPTION "-std=c++20")
    set(CMAKE_CUDA20_EXTENSION_COMPILE_OPTION "-std=c++20")
  endif()
  find_package(CUDAToolkit REQUIRED)
  set(ROTORSWEEP_KERNEL_UNITS "")
  foreach(T double float)
    foreach(MODE none twin variational tangent)
      set(unit ${CMAKE_CURRENT_BINARY_DIR}/generated/cuda/launch_kernels_${T}_${MODE}.cu)
      configure_file(cuda/src/launch_kernels.cu.in ${unit} @ONLY)
      list(APPEND ROTORSWEEP_KERNEL_UNITS ${unit})
    endforeach()
  endforeach()
  add_library(rotorsweep_cuda STATIC cuda/cuda_backend.cpp cuda/src/range_run.cpp cuda/cuda_baseline.cu
                                     ${ROTORSWEEP_KERNEL_UNITS})
  set_target_properties(rotorsweep_cuda PROPERTIES CUDA_STANDARD 20 CUDA_STANDARD_REQUIRED ON)
  target_include_directories(rotorsweep_cuda PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cuda/src)
  target_compile_options(rotorsweep_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-Xcompiler=-Wall,-Wextra>
                                                 $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow>)
  if(ROTORSWEEP_ENABLE_CUDA_FAST_FLOAT)
    target_compile_options(rotorsweep_cuda PRIVATE
                           $<$<COMPILE_LANGUAGE:CUDA>:--prec-div=false --prec-sqrt=false -ftz=true>)
    target_compile_definitions(rotorsweep_cuda PRIVATE ROTORSWEEP_ENABLE_CUDA_FAST_FLOAT=1)
  endif()
  target_link_libraries(rotorsweep_cuda PUBLIC rotorsweep::runtime PRIVATE rotorsweep_cuda_plan CUDA::cudart_static)
else()
  add_library(rotorsweep_cuda STATIC cuda/cuda_stub.cpp)
  target_link_libraries(rotorsweep_cuda PUBLIC rotorsweep::runtime PRIVATE rotorsweep::warnings)
endif()
target_include_directories(rotorsweep_cuda PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cuda/include)
add_library(rotorsweep::cuda ALIAS rotorsweep_cuda)

# drivers: parameters, sweeps, maps, analysis, writers, plots, the bench table.
file(GLOB ROTORSWEEP_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host/drivers/src/*.cpp)
add_library(rotorsweep_drivers STATIC ${ROTORSWEEP_DRIVER_SOURCES})
target_include_directories(rotorsweep_drivers
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/host/drivers/include
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# One parse of the JSON library for all of the drivers' units.
target_precompile_headers(rotorsweep_drivers PRIVATE <nlohmann/json.hpp>)
target_link_libraries(rotorsweep_drivers
  PUBLIC rotorsweep::runtime
  PRIVATE rotorsweep::warnings rotorsweep::math rotorsweep::light PNG::PNG nlohmann_json::nlohmann_json
          Eigen3::Eigen)
add_library(rotorsweep::drivers ALIAS rotorsweep_drivers)

# backends: the composition root that registers every backend of this build.
add_library(rotorsweep_backends STATIC tools/builtin_backends.cpp)
target_include_directories(rotorsweep_backends PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tools/include)
target_link_libraries(rotorsweep_backends PUBLIC rotorsweep::drivers rotorsweep::cpu rotorsweep::cuda
                      PRIVATE rotorsweep::warnings rotorsweep::light)
add_library(rotorsweep::backends ALIAS rotorsweep_backends)

# The command line as a library (every subcommand, job files, errors), which the program and
# the Python module run.
file(GLOB ROTORSWEEP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli/*.cpp)
list(REMOVE_ITEM ROTORSWEEP_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli/main.cpp)
add_library(rotorsweep_cli STATIC ${ROTORSWEEP_CLI_SOURCES})
add_library(rotorsweep::cli ALIAS rotorsweep_cli)
target_include_directories(rotorsweep_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli)
target_link_libraries(rotorsweep_cli PUBLIC rotorsweep::backends CLI11::CLI11 tomlplusplus::tomlplusplus
                                     PRIVATE rotorsweep::warnings rotorsweep::light)
# CLI11 is header-only and large: parsed once for every subcommand's unit.
target_precompile_headers(rotorsweep_cli PRIVATE <CLI/CLI.hpp>)
if(ROTORSWEEP_ENABLE_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    target_link_libraries(rotorsweep_cli PUBLIC MPI::MPI_CXX)
    target_compile_definitions(rotorsweep_cli PRIVATE ROTORSWEEP_HAVE_MPI)
  else()
    message(STATUS "no MPI found (apt-get install libopenmpi-dev openmpi-bin): building without it")
    set(ROTORSWEEP_ENABLE_MPI OFF)
  endif()
endif()
add_executable(rotorsweep tools/cli/main.cpp)
target_link_libraries(rotorsweep PRIVATE rotorsweep::cli rotorsweep::warnings)

if(ROTORSWEEP_ENABLE_PYTHON)
  add_subdirectory(python)
endif()

if(ROTORSWEEP_ENABLE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROTORSWEEP_ENABLE_BENCH)
  add_subdirectory(bench)
endif()
