#include "slds/base/random.h"

#include <cmath>

#include <glog/logging.h>

namespace slds {

double DrawUniform(std::mt19937_64* generator) {
  CHECK(generator != nullptr);
  return static_cast<double>((*generator)() >> 11) * 0x1.0p-53;
}

double DrawStandardNormal(std::mt19937_64* generator) {
  // 1 - u lies in (0, 1], so the logarithm is finite.
  const double u1 = 1.0 - DrawUniform(generator);
  const double u2 = DrawUniform(generator);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

int DrawIndex(int n, std::mt19937_64* generator) {
  CHECK_GE(n, 1);
  const int index = static_cast<int>(DrawUniform(generator) * n);
  return index < n ? index : n - 1;
}

}  // namespace slds
