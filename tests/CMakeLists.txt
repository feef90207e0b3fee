include(GoogleTest)
# Small shared test utilities (random systems, data paths).
file(GLOB SLDS_TEST_UTIL CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/testing/*.cc)
add_library(slds_testing STATIC ${SLDS_TEST_UTIL})
target_link_libraries(slds_testing PUBLIC slds GTest::gtest nlohmann_json::nlohmann_json)
target_include_directories(slds_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(slds_testing PUBLIC
  SLDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SLDS_BINARY_DIR="${CMAKE_BINARY_DIR}")

# One test program per tests/*_test.cc; every TEST becomes its own ctest entry. A test
# that includes experiments/common/ headers or runs a program of build/bin
# (testing::ProgramPath) exists only when the experiments are built; the others test
# the library alone and are built in every configuration.
file(GLOB SLDS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
set(SLDS_LIBRARY_TESTS "")
set(SLDS_PROGRAM_TESTS "")
if(NOT SLDS_BUILD_EXPERIMENTS)
  # The adversarial corpus replays bad inputs against the programs in build/bin.
  list(FILTER SLDS_TESTS EXCLUDE REGEX "adversarial_test\\.cc$")
endif()
foreach(src ${SLDS_TESTS})
  file(READ ${src} text)
  if(text MATCHES "experiments/common/|ProgramPath\\(")
    list(APPEND SLDS_PROGRAM_TESTS ${src})
  else()
    list(APPEND SLDS_LIBRARY_TESTS ${src})
  endif()
endforeach()
set(SLDS_BUILT_TESTS ${SLDS_LIBRARY_TESTS})
if(SLDS_BUILD_EXPERIMENTS)
  list(APPEND SLDS_BUILT_TESTS ${SLDS_PROGRAM_TESTS})
endif()
# Build time: compiling the test programs is most of the suite's wall time on a small
# machine, and a test's own code (set-up and checks; the numerics it checks run in the
# library, compiled with the build type's flags) does not need -O3. Test sources are
# compiled at SLDS_TEST_OPTIMIZATION (default -O1: about a third less compile time than
# -O3 here, with IEEE arithmetic unchanged: no -ffast-math, no contraction under
# -std=c++17), and, with SLDS_TEST_PRECOMPILED_HEADERS (default ON), they share one
# precompiled header of the third-party headers every test parses (GoogleTest, Eigen,
# nlohmann/json, glog), built once from slds_test_pch. With ccache, set
# sloppiness = pch_defines,time_macros so that precompiled builds are cached.
set(SLDS_TEST_OPTIMIZATION "-O1" CACHE STRING "Optimization flag of the test sources")
option(SLDS_TEST_PRECOMPILED_HEADERS "Compile the tests with one shared precompiled header" ON)
if(SLDS_TEST_PRECOMPILED_HEADERS)
  # An executable (gtest_main and no tests; never run), so that its flags are the test
  # programs' own (-fPIE; an object library would get -fPIC and its header be refused).
  add_executable(slds_test_pch ${CMAKE_CURRENT_SOURCE_DIR}/precompiled_headers.cc)
  target_link_libraries(slds_test_pch PRIVATE slds_testing GTest::gtest_main)
  target_compile_options(slds_test_pch PRIVATE ${SLDS_TEST_OPTIMIZATION})
  target_precompile_headers(slds_test_pch PRIVATE
    <gtest/gtest.h> <Eigen/Core> <Eigen/Dense> <nlohmann/json.hpp> <glog/logging.h>
    <string> <vector> <map> <memory> <sstream> <fstream> <algorithm> <cmath>)
endif()
foreach(src ${SLDS_BUILT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE slds_testing GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${SLDS_TEST_OPTIMIZATION})
  if(SLDS_TEST_PRECOMPILED_HEADERS)
    target_precompile_headers(${name} REUSE_FROM slds_test_pch)
  endif()
  if(src IN_LIST SLDS_PROGRAM_TESTS)
    target_link_libraries(${name} PRIVATE slds_experiments_common)
    # The programs it runs are built first.
    add_dependencies(${name} ${SLDS_PROGRAM_NAMES})
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The usage examples of the public headers, extracted unchanged at build time into the
# source that header_examples_test compiles (tests/header_examples/).
add_executable(extract_header_examples ${CMAKE_CURRENT_SOURCE_DIR}/header_examples/extract_examples.cc)
file(GLOB SLDS_EXAMPLE_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/base/*.h
     ${PROJECT_SOURCE_DIR}/models/*.h
     ${PROJECT_SOURCE_DIR}/mocap/*.h ${PROJECT_SOURCE_DIR}/detection/*.h
     ${PROJECT_SOURCE_DIR}/estimation/*.h ${PROJECT_SOURCE_DIR}/gait/*.h)
set(SLDS_EXAMPLES_DIR ${CMAKE_BINARY_DIR}/header_examples)
set(SLDS_EXAMPLES_TABLE ${CMAKE_CURRENT_SOURCE_DIR}/header_examples/examples.txt)
add_custom_command(OUTPUT ${SLDS_EXAMPLES_DIR}/header_examples.inc
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SLDS_EXAMPLES_DIR}
  COMMAND extract_header_examples ${PROJECT_SOURCE_DIR} ${SLDS_EXAMPLES_TABLE}
          ${SLDS_EXAMPLES_DIR}/header_examples.inc
  DEPENDS extract_header_examples ${SLDS_EXAMPLES_TABLE} ${SLDS_EXAMPLE_HEADERS}
  COMMENT "Extracting the usage examples of the public headers")
target_sources(header_examples_test PRIVATE ${SLDS_EXAMPLES_DIR}/header_examples.inc)
target_include_directories(header_examples_test PRIVATE ${SLDS_EXAMPLES_DIR})
# The examples declare what they show and take inputs they may not all use.
target_compile_options(header_examples_test PRIVATE -Wno-unused-variable
                       -Wno-unused-but-set-variable -Wno-unused-parameter)

# A separate project that consumes the installed package (find_package(slds)).
add_test(NAME consumer_project_builds_against_installed_package
  COMMAND ${CMAKE_COMMAND}
    -DSLDS_BINARY_DIR=${CMAKE_BINARY_DIR}
    -DSLDS_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer_test
    -DCXX=${CMAKE_CXX_COMPILER}
    -DEXPECTED_SOVERSION=${SLDS_SOVERSION}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer_project_builds_against_installed_package PROPERTIES TIMEOUT 600)

# The shared library (-DBUILD_SHARED_LIBS=ON). In a static build it is linked here from the
# static library's own objects (compiled position-independent, CMAKE_POSITION_INDEPENDENT_CODE),
# with the same VERSION and SOVERSION, so that CI checks the shared build, that it links with
# every symbol resolved, and that a program runs against it, without compiling the library a
# second time. A build configured with BUILD_SHARED_LIBS=ON checks its own libslds.so.
get_target_property(SLDS_TYPE slds TYPE)
if(SLDS_TYPE STREQUAL "SHARED_LIBRARY")
  set(SLDS_SHARED_TARGET slds)
else()
  set(SLDS_SHARED_TARGET slds_shared_check)
  add_library(slds_shared_check SHARED $<TARGET_OBJECTS:slds>)
  set_target_properties(slds_shared_check PROPERTIES
    OUTPUT_NAME slds VERSION ${PROJECT_VERSION} SOVERSION ${SLDS_SOVERSION}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/shared_check)
  target_link_libraries(slds_shared_check PUBLIC Eigen3::Eigen Ceres::ceres glog::glog
                        nlohmann_json::nlohmann_json)
  target_include_directories(slds_shared_check PUBLIC
    $<TARGET_PROPERTY:slds,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_options(slds_shared_check PRIVATE LINKER:--no-undefined)
endif()
# The README's C++ example, linked against the shared library and run on the shipped clips.
add_executable(quickstart_shared ${PROJECT_SOURCE_DIR}/examples/quickstart.cc)
target_link_libraries(quickstart_shared PRIVATE ${SLDS_SHARED_TARGET})
add_test(NAME shared_library_runs_the_quickstart
  COMMAND ${CMAKE_COMMAND}
    -DPROGRAM=$<TARGET_FILE:quickstart_shared>
    -DLIBRARY=$<TARGET_FILE:${SLDS_SHARED_TARGET}>
    -DEXPECTED_SOVERSION=${SLDS_SOVERSION}
    -DDATA_DIR=${PROJECT_SOURCE_DIR}/data/cmu
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_shared_test.cmake)
set_tests_properties(shared_library_runs_the_quickstart PROPERTIES TIMEOUT 300)
