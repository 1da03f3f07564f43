find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB ROTORSWEEP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/host/runtime/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/host/drivers/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cuda/*.cpp)
add_executable(rotorsweep_tests test_main.cpp ${ROTORSWEEP_TEST_SOURCES})
target_include_directories(rotorsweep_tests PRIVATE ${CMAKE_SOURCE_DIR}/cuda/src)
target_precompile_headers(rotorsweep_tests PRIVATE <gtest/gtest.h>)
target_link_libraries(rotorsweep_tests PRIVATE rotorsweep::backends rotorsweep_cuda_plan rotorsweep::warnings rotorsweep::light
                      GTest::gtest)
gtest_discover_tests(rotorsweep_tests DISCOVERY_TIMEOUT 60)

# End to end through the CLI binary.
add_executable(rotorsweep_cli_tests tools/test_cli.cpp tools/test_cli_bytes.cpp tools/test_cli_converge.cpp tools/test_cli_folders.cpp
                                     tools/test_cli_inputs.cpp tools/test_cli_cluster.cpp)
target_link_libraries(rotorsweep_cli_tests PRIVATE rotorsweep::warnings rotorsweep::light GTest::gtest GTest::gtest_main)
target_compile_definitions(rotorsweep_cli_tests PRIVATE
  ROTORSWEEP_BIN="$<TARGET_FILE:rotorsweep>"
  ROTORSWEEP_DOCS_DIR="${CMAKE_SOURCE_DIR}/docs"
  ROTORSWEEP_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}/cli_work")
add_dependencies(rotorsweep_cli_tests rotorsweep)
gtest_discover_tests(rotorsweep_cli_tests DISCOVERY_TIMEOUT 60)

# The NPY files must load with numpy itself.
find_package(Python3 COMPONENTS Interpreter)
add_test(NAME npy_loads_with_numpy
  COMMAND ${CMAKE_COMMAND} -E env "PYTHON=${Python3_EXECUTABLE}"
          sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_npy.sh $<TARGET_FILE:rotorsweep> ${CMAKE_CURRENT_BINARY_DIR}/npy_work
          ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_npy.py)
set_tests_properties(npy_loads_with_numpy PROPERTIES SKIP_RETURN_CODE 77)

# The Python package: load and plot every kind of output folder, the module against the CLI,
# the examples and the paper script at a tiny size. With ROTORSWEEP_ENABLE_PYTHON it imports the
# package staged in BUILD/python (module included); without it the module's tests skip.
if(ROTORSWEEP_ENABLE_PYTHON)
  set(pytest_python ${ROTORSWEEP_PYTHON_EXECUTABLE})
  set(pytest_path ${PROJECT_BINARY_DIR}/python)
else()
  set(pytest_python ${Python3_EXECUTABLE})
  set(pytest_path ${PROJECT_SOURCE_DIR}/python)
endif()
add_test(NAME python_package
  COMMAND ${CMAKE_COMMAND} -E env "PYTHON=${pytest_python}" "PYTHONPATH=${pytest_path}"
          sh ${CMAKE_CURRENT_SOURCE_DIR}/python/run_pytest.sh $<TARGET_FILE:rotorsweep> ${PROJECT_SOURCE_DIR})
set_tests_properties(python_package PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
