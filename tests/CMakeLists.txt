include(GoogleTest)
# Small shared test utilities (random systems, data paths).
file(GLOB SLDS_TEST_UTIL CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/testing/*.cc)
add_library(slds_testing STATIC ${SLDS_TEST_UTIL})
target_link_libraries(slds_testing PUBLIC slds GTest::gtest nlohmann_json::nlohmann_json)
target_include_directories(slds_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(slds_testing PUBLIC
  SLDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SLDS_BINARY_DIR="${CMAKE_BINARY_DIR}")

# One test program per tests/*_test.cc; every TEST becomes its own ctest entry.
file(GLOB SLDS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(NOT SLDS_BUILD_EXPERIMENTS)
  # The adversarial corpus replays bad inputs against the programs in build/bin.
  list(FILTER SLDS_TESTS EXCLUDE REGEX "adversarial_test\\.cc$")
endif()
foreach(src ${SLDS_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE slds_testing GTest::gtest_main)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
if(SLDS_BUILD_EXPERIMENTS)
  # Tests of the programs' shared code link it; program tests call build/bin.
  foreach(src ${SLDS_TESTS})
    get_filename_component(name ${src} NAME_WE)
    target_link_libraries(${name} PRIVATE slds_experiments_common)
  endforeach()
endif()

# A separate project that consumes the installed package (find_package(slds)).
add_test(NAME consumer_project_builds_against_installed_package
  COMMAND ${CMAKE_COMMAND}
    -DSLDS_BINARY_DIR=${CMAKE_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer_test
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer_project_builds_against_installed_package PROPERTIES TIMEOUT 600)
