# The Python module `slds` (pybind11), built into build/python:
#   PYTHONPATH=build/python python3 -c "import slds; print(slds.__version__)"
# Needs pybind11 (Debian: pybind11-dev python3-pybind11) and the Python headers; at run
# time numpy (python3-numpy), and pytest (python3-pytest) for its tests. scripts/setup.sh
# installs them. Without pybind11 the configuration says so and skips the module.
#
# The interpreter: Python3_EXECUTABLE if given (-DPython3_EXECUTABLE=...), else the first
# python3 on PATH that imports numpy, else /usr/bin/python3 when it does (the interpreter
# Debian's python3-numpy installs into; a pyenv or conda python3 first on PATH may lack it).
set(SLDS_PYTHON_OUTPUT_DIR ${CMAKE_BINARY_DIR}/python)

# Sets ${result} to TRUE when `python -c "import module"` succeeds.
function(slds_python_imports python module result)
  execute_process(COMMAND ${python} -c "import ${module}" RESULT_VARIABLE rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(rc EQUAL 0)
    set(${result} TRUE PARENT_SCOPE)
  else()
    set(${result} FALSE PARENT_SCOPE)
  endif()
endfunction()

if(NOT Python3_EXECUTABLE)
  find_program(SLDS_PATH_PYTHON3 NAMES python3)
  foreach(candidate ${SLDS_PATH_PYTHON3} /usr/bin/python3)
    if(EXISTS ${candidate})
      slds_python_imports(${candidate} numpy has_numpy)
      if(has_numpy)
        set(Python3_EXECUTABLE ${candidate} CACHE FILEPATH "Python of the slds module")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python3 3.7 COMPONENTS Interpreter Development.Module)
if(NOT Python3_FOUND)
  message(WARNING "SLDS_BUILD_PYTHON: no Python 3 interpreter with its headers found "
                  "(Debian: apt-get install python3-dev python3-numpy); the Python module "
                  "is not built (-DSLDS_BUILD_PYTHON=OFF silences this)")
  return()
endif()
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(WARNING "SLDS_BUILD_PYTHON: pybind11 not found (Debian: apt-get install "
                  "pybind11-dev python3-pybind11); the Python module is not built "
                  "(-DSLDS_BUILD_PYTHON=OFF silences this)")
  return()
endif()
slds_python_imports(${Python3_EXECUTABLE} numpy has_numpy)
if(NOT has_numpy)
  message(WARNING "SLDS_BUILD_PYTHON: ${Python3_EXECUTABLE} cannot import numpy (Debian: "
                  "apt-get install python3-numpy); the module builds but its arrays need it")
endif()
message(STATUS "slds Python module: ${SLDS_PYTHON_OUTPUT_DIR} for ${Python3_EXECUTABLE} "
               "(Python ${Python3_VERSION}, pybind11 ${pybind11_VERSION})")

# NO_EXTRAS: no link-time optimization or stripping (a plain, quick link against libslds).
pybind11_add_module(slds_python NO_EXTRAS slds_module.cc)
set_target_properties(slds_python PROPERTIES
  OUTPUT_NAME slds
  LIBRARY_OUTPUT_DIRECTORY ${SLDS_PYTHON_OUTPUT_DIR})
target_link_libraries(slds_python PRIVATE slds)
target_compile_options(slds_python PRIVATE -Wall -Wextra)

# The tests (python/tests/test_*.py, pytest) compare the module with the programs of
# build/bin on the shipped clips (data/cmu), so they exist only with the experiments.
if(SLDS_BUILD_TESTS AND SLDS_BUILD_EXPERIMENTS)
  slds_python_imports(${Python3_EXECUTABLE} pytest has_pytest)
  if(NOT has_pytest)
    message(WARNING "SLDS_BUILD_PYTHON: ${Python3_EXECUTABLE} cannot import pytest (Debian: "
                    "apt-get install python3-pytest); the Python tests are not registered")
    return()
  endif()
  add_test(NAME python_module_tests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(python_module_tests PROPERTIES
    TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${SLDS_PYTHON_OUTPUT_DIR};SLDS_SOURCE_DIR=${PROJECT_SOURCE_DIR};SLDS_BINARY_DIR=${CMAKE_BINARY_DIR}")
endif()
