# libFuzzer targets for the ASF and AMC readers (mocap/fuzz/, docs/mocap.md, "Fuzzing") and
# for the model-file and shard readers (gait/fuzz/). This folder sits above the library
# folders (like tests/), so it may compile sources of any of them; the fuzzers' own
# sources stay beside the readers they exercise.
#
# Needs clang: configure a separate build tree with
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#     -DSLDS_BUILD_FUZZERS=ON -DSLDS_BUILD_TESTS=OFF -DSLDS_BUILD_EXPERIMENTS=OFF \
#     -DSLDS_BUILD_BENCHMARKS=OFF
#   cmake --build build-fuzz -j1 --target asf_fuzzer amc_fuzzer
# The fuzzers compile only the mocap sources the readers need (no Ceres-linked code), all
# with -fsanitize=fuzzer,address,undefined; undefined behaviour aborts (no recovery) so
# that every sanitizer report counts as a finding.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SLDS_BUILD_FUZZERS needs clang (libFuzzer); configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ (found ${CMAKE_CXX_COMPILER_ID})")
endif()

set(SLDS_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                    -fno-omit-frame-pointer -g)

# A static library of the given sources compiled with sanitizer coverage: the readers
# and what they call. fuzzer-no-link: coverage instrumentation without a second main().
function(slds_fuzz_core name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR} ${SLDS_BUILD_INCLUDE_DIR})
  target_link_libraries(${name} PUBLIC Eigen3::Eigen glog::glog)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
endfunction()

# A libFuzzer program from source, linked with the core library.
function(slds_fuzzer name source core)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${core})
  target_compile_options(${name} PRIVATE ${SLDS_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${SLDS_FUZZ_FLAGS})
endfunction()

slds_fuzz_core(slds_mocap_fuzz_core
  ${PROJECT_SOURCE_DIR}/mocap/text_lines.cc
  ${PROJECT_SOURCE_DIR}/mocap/skeleton.cc
  ${PROJECT_SOURCE_DIR}/mocap/motion.cc
  ${PROJECT_SOURCE_DIR}/mocap/kinematics.cc
  ${PROJECT_SOURCE_DIR}/base/file_util.cc
  ${PROJECT_SOURCE_DIR}/models/sequence.cc)
foreach(name asf_fuzzer amc_fuzzer)
  slds_fuzzer(${name} ${PROJECT_SOURCE_DIR}/mocap/fuzz/${name}.cc slds_mocap_fuzz_core)
  # The AMC fuzzer reads its skeleton (the shipped CMU subject 35) at start-up.
  target_compile_definitions(${name} PRIVATE
    SLDS_FUZZ_SKELETON="${PROJECT_SOURCE_DIR}/data/cmu/35.asf")
endforeach()

# The model-file and shard-summary readers (gait/fuzz/, docs/robustness.md): the JSON
# readers and what they call, no Ceres.
#   cmake --build build-fuzz -j1 --target model_fuzzer shard_fuzzer
find_package(nlohmann_json REQUIRED)
slds_fuzz_core(slds_model_fuzz_core
  ${PROJECT_SOURCE_DIR}/base/file_util.cc
  ${PROJECT_SOURCE_DIR}/base/random.cc
  ${PROJECT_SOURCE_DIR}/models/affine_state_space.cc
  ${PROJECT_SOURCE_DIR}/models/switching_system.cc
  ${PROJECT_SOURCE_DIR}/models/model_io.cc
  ${PROJECT_SOURCE_DIR}/gait/gait_model.cc
  ${PROJECT_SOURCE_DIR}/gait/prediction_metrics.cc)
target_link_libraries(slds_model_fuzz_core PUBLIC nlohmann_json::nlohmann_json)
foreach(name model_fuzzer shard_fuzzer)
  slds_fuzzer(${name} ${PROJECT_SOURCE_DIR}/gait/fuzz/${name}.cc slds_model_fuzz_core)
endforeach()
