// Reproducible random numbers for the samplers.
//
// One Rng per chain, seeded only from (seed, chain_id) through a splitmix64
// mix, so a chain's draws do not depend on thread scheduling. Uniform and
// normal variates are produced by hand from the raw 64-bit engine output
// because std::uniform_real_distribution / std::normal_distribution are not
// specified bit-for-bit and differ between standard libraries.
//
// Example:
//   ste::mcmc::Rng rng = ste::mcmc::MakeChainRng(/*seed=*/42, /*chain_id=*/0);
//   double u = ste::mcmc::Uniform01(rng);   // [0, 1)
//   double z = ste::mcmc::StdNormal(rng);   // N(0, 1)
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace ste::mcmc {

using Rng = std::mt19937_64;

// splitmix64 step (Steele, Lea & Flood 2014): advances *state, returns a mixed word.
inline uint64_t SplitMix64(uint64_t* state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Engine seed for chain `chain_id` (0-based) of a run seeded with `seed`.
inline uint64_t ChainSeed(uint64_t seed, int chain_id) {
  uint64_t state = seed;
  const uint64_t a = SplitMix64(&state);
  uint64_t state2 = a ^ (0xD1B54A32D192ED03ULL * (static_cast<uint64_t>(chain_id) + 1ULL));
  SplitMix64(&state2);
  return SplitMix64(&state2);
}

inline Rng MakeChainRng(uint64_t seed, int chain_id) { return Rng(ChainSeed(seed, chain_id)); }

// Uniform on [0, 1) with 53 random bits.
inline double Uniform01(Rng& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Uniform on the open interval (0, 1).
inline double UniformOpen01(Rng& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

// Uniform on [lo, hi).
inline double Uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * Uniform01(rng); }

// Standard normal by Box-Muller (one variate per call, two uniforms).
inline double StdNormal(Rng& rng) {
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  const double u1 = UniformOpen01(rng);
  const double u2 = Uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

}  // namespace ste::mcmc
