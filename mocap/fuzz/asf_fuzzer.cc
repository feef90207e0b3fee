// libFuzzer target for the ASF reader (mocap/skeleton.h): every input must meet the
// contract of mocap/fuzz/reader_contracts.h (an error naming file and line with the
// output untouched, or a valid skeleton forward kinematics accepts). Address and
// undefined-behaviour sanitizers turn memory errors and UB into findings.
//
//   build-fuzz/bin/asf_fuzzer -max_total_time=300 /tmp/asf_corpus mocap/fuzz/corpus/asf
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "slds/mocap/fuzz/reader_contracts.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string contents(reinterpret_cast<const char*>(data), size);
  const std::string broken = slds::fuzz::CheckAsfContract(contents, "fuzz.asf");
  if (!broken.empty()) {
    std::fprintf(stderr, "asf_fuzzer: %s\n", broken.c_str());
    std::abort();
  }
  return 0;
}
