# The extension module rotorsweep._rotorsweep (nanobind). pip install . (scikit-build-core,
# pyproject.toml) installs it beside the pure-Python package python/rotorsweep; a plain CMake
# build puts both into BUILD/python/rotorsweep, which the tests import.
find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir OUTPUT_STRIP_TRAILING_WHITESPACE
                OUTPUT_VARIABLE nanobind_ROOT RESULT_VARIABLE nanobind_found ERROR_QUIET)
if(NOT nanobind_found EQUAL 0)
  message(FATAL_ERROR "ROTORSWEEP_ENABLE_PYTHON needs nanobind for ${Python_EXECUTABLE} "
                      "(${Python_EXECUTABLE} -m pip install nanobind, or pass -DPython_EXECUTABLE=...)")
endif()
find_package(nanobind CONFIG REQUIRED)
nanobind_add_module(_rotorsweep NB_STATIC src/module.cpp)
target_link_libraries(_rotorsweep PRIVATE rotorsweep::cli)
set(ROTORSWEEP_PYTHON_EXECUTABLE "${Python_EXECUTABLE}" CACHE INTERNAL "the Python the module is built for")

if(DEFINED SKBUILD_PROJECT_NAME)
  install(TARGETS _rotorsweep LIBRARY DESTINATION rotorsweep)
  install(DIRECTORY rotorsweep/ DESTINATION rotorsweep FILES_MATCHING PATTERN "*.py")
else()
  set(staged ${PROJECT_BINARY_DIR}/python/rotorsweep)
  set_target_properties(_rotorsweep PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${staged})
  file(GLOB package_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rotorsweep/*.py)
  add_custom_target(rotorsweep_python_package ALL
    COMMAND ${CMAKE_COMMAND} -E make_directory ${staged}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${package_sources} ${staged}
    DEPENDS ${package_sources}
    COMMENT "Staging the Python package in ${staged}")
endif()
