# The `metrolux` Python package (pybind11 over the library's layers): built into
# <build>/python/metrolux/ (the compiled _metrolux module beside the package's __init__.py), so
# that `PYTHONPATH=build/release/python python3 -c "import metrolux"` finds it. Its pytest suite
# (python/tests) runs under CTest, with the examples.

# The interpreter: Python_EXECUTABLE if given, else the first `python3` (PATH, then the system's)
# that has NumPy and pytest: a module built for one interpreter's headers is run by the same.
if(NOT Python_EXECUTABLE)
  find_program(_metrolux_path_python python3 NO_CACHE)
  foreach(candidate ${_metrolux_path_python} /usr/bin/python3)
    if(EXISTS "${candidate}")
      execute_process(COMMAND "${candidate}" -c "import numpy, pytest" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
      if(_rc EQUAL 0)
        set(Python_EXECUTABLE "${candidate}" CACHE FILEPATH "The Python the metrolux module is built for")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 2.6 CONFIG REQUIRED)
message(STATUS "metrolux Python module: for ${Python_EXECUTABLE} (Python ${Python_VERSION}, NumPy ${Python_NumPy_VERSION})")

set(METROLUX_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
pybind11_add_module(metrolux_python MODULE
  src/module.cpp src/convert.cpp src/call.cpp)
set_target_properties(metrolux_python PROPERTIES
  OUTPUT_NAME _metrolux
  LIBRARY_OUTPUT_DIRECTORY ${METROLUX_PYTHON_DIR}/metrolux)
target_link_libraries(metrolux_python PRIVATE metrolux_link_order metrolux_cli metrolux_warnings)
# The package's pure-Python part, copied next to the module (re-copied when it changes), and
# what it was built for: the interpreter's version and the folder its NumPy comes from.
configure_file(metrolux/__init__.py ${METROLUX_PYTHON_DIR}/metrolux/__init__.py COPYONLY)
execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy, os; print(os.path.dirname(os.path.dirname(numpy.__file__)))"
  OUTPUT_VARIABLE METROLUX_NUMPY_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
file(WRITE ${METROLUX_PYTHON_DIR}/metrolux/_build.py
  "# Written by CMake (python/CMakeLists.txt): the interpreter this package was built for.\n"
  "PYTHON = \"${Python_EXECUTABLE}\"\nPYTHON_VERSION = \"${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}\"\n"
  "NUMPY_SITE = \"${METROLUX_NUMPY_SITE}\"\n")

if(METROLUX_BUILD_TESTS)
  # One CTest entry per test file (they run in parallel under ctest -j), each with the build's
  # package first on the path and the CLI binary for the bit-identity checks.
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test_file ${python_tests})
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME python.${test_name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python.${test_name} PROPERTIES
      LABELS python
      ENVIRONMENT "PYTHONPATH=${METROLUX_PYTHON_DIR};METROLUX_BINARY=$<TARGET_FILE:metrolux>;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
