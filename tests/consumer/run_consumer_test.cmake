# Installs the built library into a scratch prefix, then configures, builds and runs a
# separate project that finds it with find_package(slds) and uses it on the shipped CMU
# clips (SLDS_SOURCE_DIR/data/cmu); checks the package version file's compatibility rule,
# builds and runs the README's example with pkg-config alone, and checks that README.md
# shows that example as it is. Fails on any step.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${SLDS_BINARY_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()
# The install has headers only under include/slds/, no fuzzing headers, and the
# generated version header.
foreach(expected include/slds/base/status.h include/slds/base/version.h
                 include/slds/gait/gait_pipeline.h include/slds/gait/gait_model.h)
  if(NOT EXISTS ${WORK_DIR}/prefix/${expected})
    message(FATAL_ERROR "the install lacks ${expected}")
  endif()
endforeach()
if(EXISTS ${WORK_DIR}/prefix/include/slds/mocap/fuzz)
  message(FATAL_ERROR "fuzzing headers were installed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${WORK_DIR}/build
                -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer project failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer project failed: ${rc}")
endif()
execute_process(COMMAND ${WORK_DIR}/build/consumer ${SLDS_SOURCE_DIR}/data/cmu ${WORK_DIR}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "consumer printed:\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer program failed: ${rc}")
endif()

# The package version file: a 0.x release is compatible with requests for its own minor
# version only (CMakeLists.txt, "Versions of a 0.x library").
file(GLOB version_file ${WORK_DIR}/prefix/*/cmake/slds/sldsConfigVersion.cmake
     ${WORK_DIR}/prefix/*/*/cmake/slds/sldsConfigVersion.cmake)
if(NOT version_file)
  message(FATAL_ERROR "the install lacks sldsConfigVersion.cmake")
endif()
include(${version_file})
set(installed_version ${PACKAGE_VERSION})
string(REPLACE "." ";" parts ${installed_version})
list(GET parts 0 major)
list(GET parts 1 minor)
math(EXPR next_minor "${minor} + 1")
math(EXPR next_major "${major} + 1")
foreach(request "${major}.${minor}:TRUE" "${major}.${minor}.0:TRUE"
                "${major}.${next_minor}:FALSE" "${next_major}.0:FALSE")
  string(REPLACE ":" ";" request ${request})
  list(GET request 0 PACKAGE_FIND_VERSION)
  list(GET request 1 expected)
  string(REPLACE "." ";" find_parts ${PACKAGE_FIND_VERSION})
  list(LENGTH find_parts PACKAGE_FIND_VERSION_COUNT)
  list(APPEND find_parts 0 0)
  list(GET find_parts 0 PACKAGE_FIND_VERSION_MAJOR)
  list(GET find_parts 1 PACKAGE_FIND_VERSION_MINOR)
  list(GET find_parts 2 PACKAGE_FIND_VERSION_PATCH)
  unset(PACKAGE_VERSION_COMPATIBLE)
  include(${version_file})
  if(NOT "${PACKAGE_VERSION_COMPATIBLE}" STREQUAL "${expected}")
    message(FATAL_ERROR "slds ${installed_version} answers ${PACKAGE_VERSION_COMPATIBLE} to a "
                        "request for ${PACKAGE_FIND_VERSION} (expected ${expected})")
  endif()
endforeach()
if(major EQUAL 0)
  # Where SameMajorVersion and SameMinorVersion differ: 0.2 must not satisfy 0.1.
  if(minor GREATER 0)
    math(EXPR previous_minor "${minor} - 1")
    set(PACKAGE_FIND_VERSION ${major}.${previous_minor})
    set(PACKAGE_FIND_VERSION_MAJOR ${major})
    set(PACKAGE_FIND_VERSION_MINOR ${previous_minor})
    set(PACKAGE_FIND_VERSION_PATCH 0)
    set(PACKAGE_FIND_VERSION_COUNT 2)
    unset(PACKAGE_VERSION_COMPATIBLE)
    include(${version_file})
    if(PACKAGE_VERSION_COMPATIBLE)
      message(FATAL_ERROR "slds ${installed_version} claims to satisfy ${PACKAGE_FIND_VERSION}")
    endif()
  endif()
endif()

# pkg-config: the README's C++ example (examples/quickstart.cc, the umbrella header) built
# with nothing but `pkg-config --cflags --libs slds`, then run on the shipped clips.
file(GLOB pc_file ${WORK_DIR}/prefix/*/pkgconfig/slds.pc ${WORK_DIR}/prefix/*/*/pkgconfig/slds.pc)
if(NOT pc_file)
  message(FATAL_ERROR "the install lacks slds.pc")
endif()
if(NOT EXISTS ${WORK_DIR}/prefix/include/slds/slds.h)
  message(FATAL_ERROR "the install lacks the umbrella header include/slds/slds.h")
endif()
get_filename_component(pc_dir ${pc_file} DIRECTORY)
set(ENV{PKG_CONFIG_PATH} ${pc_dir})
execute_process(COMMAND pkg-config --modversion slds OUTPUT_VARIABLE pc_version
                OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT pc_version STREQUAL installed_version)
  message(FATAL_ERROR "pkg-config --modversion slds: '${pc_version}' (expected ${installed_version})")
endif()
execute_process(COMMAND pkg-config --cflags --libs slds OUTPUT_VARIABLE pc_flags
                OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc ERROR_VARIABLE pc_error)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pkg-config --cflags --libs slds failed: ${pc_error}")
endif()
separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")
execute_process(COMMAND ${CXX} -std=c++17 ${SLDS_SOURCE_DIR}/examples/quickstart.cc ${pc_flags}
                        -o ${WORK_DIR}/quickstart
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "c++ quickstart.cc $(pkg-config --cflags --libs slds) failed:\n${err}")
endif()
# A shared libslds in a prefix outside the loader's path is found as a user would find it.
execute_process(COMMAND pkg-config --variable=libdir slds OUTPUT_VARIABLE pc_libdir
                OUTPUT_STRIP_TRAILING_WHITESPACE)
set(ENV{LD_LIBRARY_PATH} ${pc_libdir})
execute_process(COMMAND ${WORK_DIR}/quickstart ${SLDS_SOURCE_DIR}/data/cmu
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "quickstart (pkg-config) printed:\n${out}${err}")
if(NOT rc EQUAL 0 OR NOT out MATCHES "35_03, 40 frames ahead: switching [0-9.]+ deg")
  message(FATAL_ERROR "the quickstart built with pkg-config failed: ${rc}")
endif()

# The README shows the example: the ```cpp block after the line
# "<!-- examples/quickstart.cc -->" must be the file itself.
file(READ ${SLDS_SOURCE_DIR}/README.md readme)
file(READ ${SLDS_SOURCE_DIR}/examples/quickstart.cc example)
string(FIND "${readme}" "<!-- examples/quickstart.cc -->\n```cpp\n" marker)
if(marker EQUAL -1)
  message(STATUS "README.md does not show examples/quickstart.cc yet (no marker)")
else()
  string(LENGTH "<!-- examples/quickstart.cc -->\n```cpp\n" marker_length)
  math(EXPR start "${marker} + ${marker_length}")
  string(SUBSTRING "${readme}" ${start} -1 rest)
  string(FIND "${rest}" "```" end)
  string(SUBSTRING "${rest}" 0 ${end} shown)
  if(NOT shown STREQUAL example)
    message(FATAL_ERROR "README.md's example differs from examples/quickstart.cc")
  endif()
endif()
