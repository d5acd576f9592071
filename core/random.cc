#include "core/random.h"

#include <stdexcept>
#include <string>

namespace uavcr {

uint64_t SplitMix64(uint64_t* state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double UniformReal(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * UnitDouble(rng());
}

int UniformIndex(std::mt19937_64& rng, int n) {
  if (n <= 0) throw std::invalid_argument("UniformIndex: n=" + std::to_string(n));
  const uint64_t un = static_cast<uint64_t>(n);
  // Rejection keeps it unbiased: accept only below the largest multiple of n.
  const uint64_t skip = (0 - un) % un;  // 2^64 mod n
  while (true) {
    const uint64_t r = rng();
    if (r >= skip) return static_cast<int>(r % un);
  }
}

}  // namespace uavcr
