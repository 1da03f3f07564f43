find_package(benchmark REQUIRED)
add_executable(rotorsweep_bench bench_backends.cpp)
target_link_libraries(rotorsweep_bench PRIVATE rotorsweep::host rotorsweep::warnings benchmark::benchmark)
