# The extension module rotorsweep._rotorsweep (nanobind), installed beside the pure-Python
# package python/rotorsweep by scikit-build-core (pyproject.toml).
find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir OUTPUT_STRIP_TRAILING_WHITESPACE
                OUTPUT_VARIABLE nanobind_ROOT RESULT_VARIABLE nanobind_found)
if(NOT nanobind_found EQUAL 0)
  message(FATAL_ERROR "ROTORSWEEP_ENABLE_PYTHON needs nanobind for ${Python_EXECUTABLE} (pip install nanobind)")
endif()
find_package(nanobind CONFIG REQUIRED)
nanobind_add_module(_rotorsweep NB_STATIC src/module.cpp)
target_link_libraries(_rotorsweep PRIVATE rotorsweep::cli)
if(DEFINED SKBUILD_PROJECT_NAME)
  install(TARGETS _rotorsweep LIBRARY DESTINATION rotorsweep)
  install(DIRECTORY rotorsweep/ DESTINATION rotorsweep FILES_MATCHING PATTERN "*.py")
endif()
