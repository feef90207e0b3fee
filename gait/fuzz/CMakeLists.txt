# libFuzzer targets for the model-file and shard-summary readers (docs/robustness.md).
#
# Built with the mocap fuzzers (mocap/fuzz/CMakeLists.txt) in a clang build tree:
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#     -DSLDS_BUILD_FUZZERS=ON -DSLDS_BUILD_TESTS=OFF -DSLDS_BUILD_EXPERIMENTS=OFF \
#     -DSLDS_BUILD_BENCHMARKS=OFF
#   cmake --build build-fuzz -j1 --target model_fuzzer shard_fuzzer
# Only the readers and what they call are compiled (no Ceres), all with
# -fsanitize=fuzzer,address,undefined and no recovery, so every report is a finding.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SLDS_BUILD_FUZZERS needs clang (libFuzzer); configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ (found ${CMAKE_CXX_COMPILER_ID})")
endif()
find_package(nlohmann_json REQUIRED)

set(SLDS_MODEL_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                          -fno-omit-frame-pointer -g)

add_library(slds_model_fuzz_core STATIC
  ${PROJECT_SOURCE_DIR}/models/file_util.cc
  ${PROJECT_SOURCE_DIR}/models/random.cc
  ${PROJECT_SOURCE_DIR}/models/affine_state_space.cc
  ${PROJECT_SOURCE_DIR}/models/switching_system.cc
  ${PROJECT_SOURCE_DIR}/models/model_io.cc
  ${PROJECT_SOURCE_DIR}/gait/gait_model.cc
  ${PROJECT_SOURCE_DIR}/gait/prediction_metrics.cc)
target_include_directories(slds_model_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR} ${SLDS_BUILD_INCLUDE_DIR})
target_link_libraries(slds_model_fuzz_core PUBLIC Eigen3::Eigen glog::glog
                      nlohmann_json::nlohmann_json)
target_compile_options(slds_model_fuzz_core PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=all -fno-omit-frame-pointer -g)

foreach(name model_fuzzer shard_fuzzer)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE slds_model_fuzz_core)
  target_compile_options(${name} PRIVATE ${SLDS_MODEL_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${SLDS_MODEL_FUZZ_FLAGS})
endforeach()
