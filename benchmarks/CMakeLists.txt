# One Google Benchmark program per benchmarks/*_benchmark.cc, in build/bin.
file(GLOB SLDS_BENCHMARKS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
foreach(src ${SLDS_BENCHMARKS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE slds benchmark::benchmark nlohmann_json::nlohmann_json)
  # Benchmarks that need the shipped sample find it in the source tree.
  target_compile_definitions(${name} PRIVATE SLDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
