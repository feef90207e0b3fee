# slds: switching linear dynamical systems of human motion, switches at ground contacts.
cmake_minimum_required(VERSION 3.16)
project(slds VERSION 0.3.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Every program lands in build/bin (docs/design.md, "Programs").
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SLDS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SLDS_BUILD_EXPERIMENTS "Build the experiment programs" ON)
option(SLDS_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SLDS_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(SLDS_BUILD_PYTHON "Build the Python module slds in build/python (needs pybind11)" ON)
# BUILD_SHARED_LIBS (CMake's own switch, default OFF) makes libslds a shared library.

# Never -march=native: the packaged Ceres is built without it and Eigen's alignment
# assumptions then differ between our objects and libceres (docs/design.md, "Measured facts").
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.0 REQUIRED)
find_package(glog REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)

# The library folders, in the order of the arrows (each may include only those before it).
set(SLDS_LIBRARY_FOLDERS base models mocap detection estimation gait)
# The library: every .cc below the library folders. Tests, programs and benchmarks
# live elsewhere, so a glob is safe here and keeps folders independent.
set(SLDS_SOURCE_GLOBS "")
foreach(dir ${SLDS_LIBRARY_FOLDERS})
  list(APPEND SLDS_SOURCE_GLOBS ${PROJECT_SOURCE_DIR}/${dir}/*.cc)
endforeach()
file(GLOB SLDS_SOURCES CONFIGURE_DEPENDS ${SLDS_SOURCE_GLOBS})
add_library(slds ${SLDS_SOURCES})
add_library(slds::slds ALIAS slds)
# Versions of a 0.x library: every minor release may change the API and the ABI (the
# semantic-versioning rule for 0.x, and this project's practice: 0.1 -> 0.2 moved headers
# into gait/, made Status [[nodiscard]] and changed the model file format; 0.2 -> 0.3 moved
# status, file, random, numerics and plotting headers from models/ to base/), patch releases
# do not. So a consumer asking for 0.2 accepts 0.2.x only (SameMinorVersion; with
# SameMajorVersion 0.9 would satisfy a request for 0.2), and the shared library's soname
# carries major.minor (libslds.so.0.2). From 1.0 on, the major version alone.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(SLDS_VERSION_COMPATIBILITY SameMinorVersion)
  set(SLDS_SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
else()
  set(SLDS_VERSION_COMPATIBILITY SameMajorVersion)
  set(SLDS_SOVERSION ${PROJECT_VERSION_MAJOR})
endif()
# No slds_EXPORTS define (the library marks no symbols for export): the objects of a shared
# build are then those of the static one, which tests/CMakeLists.txt links into its
# shared-library check.
set_target_properties(slds PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${SLDS_SOVERSION}
                      DEFINE_SYMBOL "")
get_target_property(SLDS_LIBRARY_TYPE slds TYPE)
if(SLDS_LIBRARY_TYPE STREQUAL "SHARED_LIBRARY")
  # Every symbol the library uses is resolved at its own link (a missing dependency fails
  # here, not in a consumer).
  target_link_options(slds PRIVATE LINKER:--no-undefined)
endif()
# Headers are included as "slds/<folder>/<name>.h", in the build tree as once installed:
# build/include/slds/<folder> is a link to each library folder, so only library folders
# are reachable by that prefix ("slds/experiments/..." does not resolve) and nothing
# outside them is on the library's include path.
set(SLDS_BUILD_INCLUDE_DIR ${CMAKE_BINARY_DIR}/include)
if(IS_SYMLINK ${SLDS_BUILD_INCLUDE_DIR}/slds)
  file(REMOVE ${SLDS_BUILD_INCLUDE_DIR}/slds)  # a build tree of 0.2.0 linked the whole root
endif()
file(MAKE_DIRECTORY ${SLDS_BUILD_INCLUDE_DIR}/slds)
foreach(dir ${SLDS_LIBRARY_FOLDERS})
  if(NOT EXISTS ${SLDS_BUILD_INCLUDE_DIR}/slds/${dir})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${dir} ${SLDS_BUILD_INCLUDE_DIR}/slds/${dir} SYMBOLIC)
  endif()
endforeach()
# The version header is generated from project(VERSION); it lives beside the link in a
# directory of generated headers, and is installed as slds/base/version.h.
set(SLDS_GENERATED_INCLUDE_DIR ${CMAKE_BINARY_DIR}/generated)
configure_file(cmake/version.h.in ${SLDS_GENERATED_INCLUDE_DIR}/slds/base/version.h @ONLY)
# The umbrella header slds/slds.h includes every public header (those installed below: a
# library folder's own *.h, not internal/), so it cannot fall behind the folders: it is
# generated from their headers at configure time.
set(SLDS_HEADER_GLOBS "")
foreach(dir ${SLDS_LIBRARY_FOLDERS})
  list(APPEND SLDS_HEADER_GLOBS ${PROJECT_SOURCE_DIR}/${dir}/*.h)
endforeach()
file(GLOB SLDS_PUBLIC_HEADERS CONFIGURE_DEPENDS ${SLDS_HEADER_GLOBS})
set(SLDS_UMBRELLA_INCLUDES "#include \"slds/base/version.h\"\n")
foreach(header ${SLDS_PUBLIC_HEADERS})
  file(RELATIVE_PATH relative ${PROJECT_SOURCE_DIR} ${header})
  string(APPEND SLDS_UMBRELLA_INCLUDES "#include \"slds/${relative}\"\n")
endforeach()
configure_file(cmake/slds.h.in ${SLDS_GENERATED_INCLUDE_DIR}/slds/slds.h @ONLY)
target_include_directories(slds PUBLIC
  $<BUILD_INTERFACE:${SLDS_BUILD_INCLUDE_DIR}>
  $<BUILD_INTERFACE:${SLDS_GENERATED_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(slds PUBLIC Eigen3::Eigen Ceres::ceres glog::glog
                      nlohmann_json::nlohmann_json)
target_compile_options(slds PRIVATE -Wall -Wextra)

if(SLDS_BUILD_EXPERIMENTS)
  find_package(gflags REQUIRED)  # the programs' flags; the library does not use it
  add_subdirectory(experiments)
endif()
if(SLDS_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()
if(SLDS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SLDS_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SLDS_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# Installed package: find_package(slds) then target_link_libraries(... slds::slds).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS slds EXPORT sldsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Public headers only: internal headers (<folder>/internal/, shared by a folder's own
# files) and fuzzing helpers (mocap/fuzz) are not part of the library's API.
foreach(dir ${SLDS_LIBRARY_FOLDERS})
  install(DIRECTORY ${dir}/ DESTINATION include/slds/${dir} FILES_MATCHING PATTERN "*.h"
          PATTERN "fuzz" EXCLUDE PATTERN "internal" EXCLUDE)
endforeach()
install(FILES ${SLDS_GENERATED_INCLUDE_DIR}/slds/base/version.h
        DESTINATION include/slds/base)
install(FILES ${SLDS_GENERATED_INCLUDE_DIR}/slds/slds.h DESTINATION include/slds)
# pkg-config (slds.pc), relocatable: the prefix is found from the file's own folder, so
# `cmake --install build --prefix DIR` gives a working DIR/.../pkgconfig/slds.pc.
# Ceres ships no .pc file: it is named by -lceres (a shared library on Debian, which
# brings its own dependencies). A static libslds needs it in Libs, a shared one only in
# Libs.private.
set(SLDS_PKGCONFIG_DIR ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(RELATIVE_PATH SLDS_PKGCONFIG_TO_PREFIX /prefix/${SLDS_PKGCONFIG_DIR} /prefix)
string(REGEX REPLACE "/$" "" SLDS_PKGCONFIG_TO_PREFIX "${SLDS_PKGCONFIG_TO_PREFIX}")
if(SLDS_LIBRARY_TYPE STREQUAL "SHARED_LIBRARY")
  set(SLDS_PKGCONFIG_LIBS "-L\${libdir} -lslds")
  set(SLDS_PKGCONFIG_LIBS_PRIVATE "-lceres")
else()
  set(SLDS_PKGCONFIG_LIBS "-L\${libdir} -lslds -lceres")
  set(SLDS_PKGCONFIG_LIBS_PRIVATE "")
endif()
configure_file(cmake/slds.pc.in ${CMAKE_BINARY_DIR}/slds.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/slds.pc DESTINATION ${SLDS_PKGCONFIG_DIR})
install(FILES LICENSE CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/slds)
install(EXPORT sldsTargets NAMESPACE slds:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slds)
configure_package_config_file(cmake/sldsConfig.cmake.in
  ${CMAKE_BINARY_DIR}/sldsConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slds)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/sldsConfigVersion.cmake
  COMPATIBILITY ${SLDS_VERSION_COMPATIBILITY})
install(FILES ${CMAKE_BINARY_DIR}/sldsConfig.cmake ${CMAKE_BINARY_DIR}/sldsConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slds)
