# Shared helpers of the programs (flag checks, summary JSON, figures).
file(GLOB SLDS_EXPERIMENT_COMMON CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cc)
add_library(slds_experiments_common STATIC ${SLDS_EXPERIMENT_COMMON})
target_link_libraries(slds_experiments_common PUBLIC slds gflags nlohmann_json::nlohmann_json)
# Programs include their own helpers as "experiments/common/...".
target_include_directories(slds_experiments_common PUBLIC ${PROJECT_SOURCE_DIR})

# One program per experiments/*.cc, named after the file, in build/bin.
file(GLOB SLDS_PROGRAMS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
set(program_names "")
foreach(src ${SLDS_PROGRAMS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE slds_experiments_common)
  list(APPEND program_names ${name})
endforeach()
# For the program tests (tests/CMakeLists.txt), which run these.
set(SLDS_PROGRAM_NAMES ${program_names} PARENT_SCOPE)
