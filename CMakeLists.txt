cmake_minimum_required(VERSION 3.20)
project(rotorsweep VERSION 0.1.0 DESCRIPTION "Ensemble integrator for bladed Jeffcott rotor sweeps" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROTORSWEEP_ENABLE_TESTS "Build the GoogleTest suite" ON)
option(ROTORSWEEP_ENABLE_BENCH "Build the Google Benchmark programs" ON)
option(ROTORSWEEP_ENABLE_CUDA "Build the CUDA backend" OFF)
option(ROTORSWEEP_ENABLE_MPI "Build MPI partitioning" OFF)
option(ROTORSWEEP_ENABLE_PYTHON "Build the Python module" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# ISO mode: no implicit FMA contraction, so every backend rounds the same expressions.
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Threads REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)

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
target_compile_features(rotorsweep_kernels INTERFACE cxx_std_20)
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
  host/src/config_file.cpp)
target_include_directories(rotorsweep_host
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/host/include
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rotorsweep_host
  PUBLIC rotorsweep::kernels Threads::Threads
  PRIVATE rotorsweep::warnings rotorsweep::math PNG::PNG nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
add_library(rotorsweep::host ALIAS rotorsweep_host)

add_executable(rotorsweep tools/rotorsweep.cpp)
target_link_libraries(rotorsweep PRIVATE rotorsweep::host rotorsweep::warnings CLI11::CLI11)

if(ROTORSWEEP_ENABLE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROTORSWEEP_ENABLE_BENCH)
  add_subdirectory(bench)
endif()
