// Shared test utilities: where the shared data live, random stable systems, programs.
#ifndef SLDS_TESTS_TESTING_TEST_UTIL_H_
#define SLDS_TESTS_TESTING_TEST_UTIL_H_

#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "slds/models/affine_state_space.h"

namespace slds {
namespace testing {

// ../shared/data/cmu, sysid and bandai next to the source tree ($SLDS_SHARED_DATA
// instead of ../shared/data when set); empty string if the folder is absent (tests then
// GTEST_SKIP with a clear message).
std::string SharedCmuDir();
std::string SharedSysidDir();
std::string SharedBandaiDir();
// data/cmu inside the repository (the shipped subject-35 sample).
std::string RepoCmuDir();
// The shipped skeleton data/cmu/35.asf and clip data/cmu/<clip>.amc: their paths in *asf
// and *amc, and an empty string; or, when either file is missing from the repository,
// the message the caller skips with (GTEST_SKIP() << message).
std::string MissingShippedClip(const std::string& clip, std::string* asf, std::string* amc);

// A path under build/test_tmp/ (created), for files a test writes.
std::string TempPath(const std::string& name);

// A program in build/bin.
std::string ProgramPath(const std::string& name);

// Runs a shell command, returns its exit code; stdout+stderr go to *output if given.
int RunCommand(const std::string& command, std::string* output = nullptr);

// A JSON file (a program's summary); a read or parse failure is a test failure naming
// the path, and gives an empty object.
nlohmann::json ReadJsonOrFail(const std::string& path);

// A random stable system: eigenvalues of A with moduli drawn uniformly in
// [min_modulus, max_modulus] (complex pairs where n allows), random C, b, K, R = I*r.
AffineStateSpace RandomStableSystem(int n, int m, std::mt19937_64* generator,
                                    double min_modulus = 0.5, double max_modulus = 0.95);

}  // namespace testing
}  // namespace slds

#define SLDS_SKIP_IF_EMPTY(dir, what)                                            \
  if ((dir).empty()) {                                                           \
    GTEST_SKIP() << what << " not found next to the source tree (../shared/data); " \
                 << "skipping this data test";                                    \
  }

#endif  // SLDS_TESTS_TESTING_TEST_UTIL_H_
