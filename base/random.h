// Seeded random draws that are bit-identical on every platform.
//
// std::normal_distribution and std::uniform_int_distribution are implementation-defined,
// so the same seed could give different synthesized motion with another standard
// library. These draw from std::mt19937_64 (whose output the standard fixes) with
// fixed formulas: uniform in [0, 1) from the top 53 bits, normals by Box-Muller.
//
//   std::mt19937_64 generator(seed);
//   double z = slds::DrawStandardNormal(&generator);
//   int index = slds::DrawIndex(bank_size, &generator);
#ifndef SLDS_BASE_RANDOM_H_
#define SLDS_BASE_RANDOM_H_

#include <cstdint>
#include <random>

namespace slds {

// Uniform in [0, 1).
double DrawUniform(std::mt19937_64* generator);

// Standard normal N(0, 1) (Box-Muller; one draw per two uniforms, no caching, so the
// sequence of draws depends only on the number of calls).
double DrawStandardNormal(std::mt19937_64* generator);

// Uniform integer in [0, n), n >= 1.
int DrawIndex(int n, std::mt19937_64* generator);

}  // namespace slds

#endif  // SLDS_BASE_RANDOM_H_
