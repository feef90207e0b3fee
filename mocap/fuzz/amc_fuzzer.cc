// libFuzzer target for the AMC reader and writer (mocap/motion.h): every input, read as
// an AMC file of CMU subject 35 (data/cmu/35.asf, read once at start-up; the path is
// compiled in as SLDS_FUZZ_SKELETON), must meet the contract of
// mocap/fuzz/reader_contracts.h (an error naming file and line with the output
// untouched, or a valid motion that survives a 17-digit write/read round trip bit for
// bit and that forward kinematics accepts). Address and undefined-behaviour sanitizers
// turn memory errors and UB into findings.
//
//   build-fuzz/bin/amc_fuzzer -max_total_time=300 /tmp/amc_corpus mocap/fuzz/corpus/amc
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "slds/mocap/fuzz/reader_contracts.h"

namespace {

const slds::Skeleton& FuzzSkeleton() {
  static const slds::Skeleton* skeleton = [] {
    auto* s = new slds::Skeleton;
    const slds::Status status = slds::ReadAsf(SLDS_FUZZ_SKELETON, s);
    if (!status.ok()) {
      std::fprintf(stderr, "amc_fuzzer: cannot read the skeleton: %s\n",
                   status.message().c_str());
      std::abort();
    }
    return s;
  }();
  return *skeleton;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  FuzzSkeleton();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string contents(reinterpret_cast<const char*>(data), size);
  const std::string broken = slds::fuzz::CheckAmcContract(contents, "fuzz.amc", FuzzSkeleton());
  if (!broken.empty()) {
    std::fprintf(stderr, "amc_fuzzer: %s\n", broken.c_str());
    std::abort();
  }
  return 0;
}
