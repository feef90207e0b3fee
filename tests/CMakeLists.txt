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
foreach(src ${SLDS_BUILT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE slds_testing GTest::gtest_main)
  if(src IN_LIST SLDS_PROGRAM_TESTS)
    target_link_libraries(${name} PRIVATE slds_experiments_common)
    # The programs it runs are built first.
    add_dependencies(${name} ${SLDS_PROGRAM_NAMES})
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# A separate project that consumes the installed package (find_package(slds)).
add_test(NAME consumer_project_builds_against_installed_package
  COMMAND ${CMAKE_COMMAND}
    -DSLDS_BINARY_DIR=${CMAKE_BINARY_DIR}
    -DSLDS_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer_test
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer_project_builds_against_installed_package PROPERTIES TIMEOUT 600)
