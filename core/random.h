// Random numbers that are the same on every platform and standard library: the generators
// and the mappings to numbers that scenarios, city traffic, random weights and the trainer
// draw from (std:: distributions are implementation-defined, so none is used).
//
// Pure functions of their arguments and the generator's state; a generator is not
// thread-safe, the functions share no state.
#ifndef UAVCR_CORE_RANDOM_H_
#define UAVCR_CORE_RANDOM_H_

#include <cstdint>
#include <random>

namespace uavcr {

// SplitMix64 (Steele, Lea and Flood 2014; Vigna's reference splitmix64.c): advances *state
// by the golden-ratio increment and returns the mix of the new state.
uint64_t SplitMix64(uint64_t* state);
// The same step on a copy: the mix of x + the increment. A hash of one 64-bit value.
inline uint64_t SplitMix64Hash(uint64_t x) { return SplitMix64(&x); }

// The top 53 bits of `bits` as a double in [0, 1): exact, every value equally likely.
inline double UnitDouble(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }
// The top 24 bits of `bits` as a float in [0, 1) (exact in float).
inline float UnitFloat(uint64_t bits) {
  return static_cast<float>(bits >> 40) * (1.0f / 16777216.0f);
}

// Uniform double in [lo, hi) from one draw of `rng`.
double UniformReal(std::mt19937_64& rng, double lo, double hi);
// Uniform integer in [0, n), unbiased (rejection); n must be positive (std::invalid_argument).
int UniformIndex(std::mt19937_64& rng, int n);

}  // namespace uavcr

#endif  // UAVCR_CORE_RANDOM_H_
