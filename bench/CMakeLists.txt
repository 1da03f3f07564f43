find_package(benchmark REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Boost 1.65 REQUIRED)  # header-only odeint, for the baseline
add_executable(rotorsweep_bench bench_backends.cpp)
target_link_libraries(rotorsweep_bench PRIVATE rotorsweep::backends rotorsweep::warnings benchmark::benchmark
                      OpenMP::OpenMP_CXX Boost::headers)
