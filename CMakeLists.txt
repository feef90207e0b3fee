# slds: switching linear dynamical systems of human motion, switches at ground contacts.
cmake_minimum_required(VERSION 3.16)
project(slds VERSION 0.2.0 LANGUAGES CXX)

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

# Never -march=native: the packaged Ceres is built without it and Eigen's alignment
# assumptions then differ between our objects and libceres (docs/design.md, "Measured facts").
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.0 REQUIRED)
find_package(glog REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)

# The library folders, in the order of the arrows (each may include only those before it).
set(SLDS_LIBRARY_FOLDERS models mocap detection estimation gait)
# The library: every .cc below the library folders. Tests, programs and benchmarks
# live elsewhere, so a glob is safe here and keeps folders independent.
set(SLDS_SOURCE_GLOBS "")
foreach(dir ${SLDS_LIBRARY_FOLDERS})
  list(APPEND SLDS_SOURCE_GLOBS ${PROJECT_SOURCE_DIR}/${dir}/*.cc)
endforeach()
file(GLOB SLDS_SOURCES CONFIGURE_DEPENDS ${SLDS_SOURCE_GLOBS})
add_library(slds ${SLDS_SOURCES})
add_library(slds::slds ALIAS slds)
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
# directory of generated headers, and is installed as slds/models/version.h.
set(SLDS_GENERATED_INCLUDE_DIR ${CMAKE_BINARY_DIR}/generated)
configure_file(cmake/version.h.in ${SLDS_GENERATED_INCLUDE_DIR}/slds/models/version.h @ONLY)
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
if(SLDS_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# Installed package: find_package(slds) then target_link_libraries(... slds::slds).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS slds EXPORT sldsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# Public headers only: internal headers (<folder>/internal/, shared by a folder's own
# files) and fuzzing helpers (mocap/fuzz) are not part of the library's API.
foreach(dir ${SLDS_LIBRARY_FOLDERS})
  install(DIRECTORY ${dir}/ DESTINATION include/slds/${dir} FILES_MATCHING PATTERN "*.h"
          PATTERN "fuzz" EXCLUDE PATTERN "internal" EXCLUDE)
endforeach()
install(FILES ${SLDS_GENERATED_INCLUDE_DIR}/slds/models/version.h
        DESTINATION include/slds/models)
install(FILES LICENSE CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/slds)
install(EXPORT sldsTargets NAMESPACE slds:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slds)
configure_package_config_file(cmake/sldsConfig.cmake.in
  ${CMAKE_BINARY_DIR}/sldsConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slds)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/sldsConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/sldsConfig.cmake ${CMAKE_BINARY_DIR}/sldsConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slds)
