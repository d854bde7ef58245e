// NumpyRandom: a re-implementation of NumPy 1.x's legacy `RandomState` (MT19937), so that
// seeded corruptions draw the same numbers as the original Python code.
//
// Written from the published algorithms: MT19937 with the `init_genrand` seeding that
// `RandomState.seed(int)` uses, 53-bit doubles from two 32-bit outputs, the polar Box-Muller
// `gauss` that caches its second value, masked rejection for `randint`, and the legacy
// Poisson samplers (multiplication for lam < 10, PTRS transformed rejection otherwise).
//
// Thread-safety: not thread-safe; one instance per thread (each corruption call makes its own).
#pragma once

#include <cstdint>

namespace scat::corrupt {

class NumpyRandom {
 public:
  // Equivalent to `np.random.seed(seed)`.
  explicit NumpyRandom(uint32_t seed);

  uint32_t NextUint32() {
    if (pos_ >= kN) Twist();
    uint32_t y = state_[pos_++];
    y ^= (y >> 11);
    y ^= (y << 7) & 0x9d2c5680U;
    y ^= (y << 15) & 0xefc60000U;
    y ^= (y >> 18);
    return y;
  }

  // `np.random.random_sample()`: [0, 1) with 53 random bits.
  double RandomSample() {
    const uint32_t a = NextUint32() >> 5, b = NextUint32() >> 6;
    return (a * 67108864.0 + b) / 9007199254740992.0;
  }

  // `np.random.uniform(low, high)`.
  double Uniform(double low, double high) { return low + (high - low) * RandomSample(); }

  // `np.random.standard_normal()` (legacy polar method with a cached value).
  double Gauss();

  // `np.random.normal(loc, scale)`.
  double Normal(double loc, double scale) { return loc + scale * Gauss(); }

  // `np.random.randint(low, high)`: an integer in [low, high). REQUIRES: low < high.
  int64_t RandInt(int64_t low, int64_t high);

  // `np.random.poisson(lam)`. REQUIRES: lam >= 0.
  int64_t Poisson(double lam);

 private:
  static constexpr int kN = 624;
  void Twist();  // regenerates the whole block of 624 words (MT19937's genrand)
  uint32_t state_[kN];
  int pos_ = kN;
  bool has_gauss_ = false;
  double gauss_ = 0.0;
};

// Poisson sampling with per-lambda constants cached, for arrays whose lambdas take few distinct
// values (uint8 images): gives exactly NumpyRandom::Poisson's draws, faster.
class PoissonSampler {
 public:
  explicit PoissonSampler(double lam);
  int64_t Sample(NumpyRandom& rng) const;

 private:
  double lam_ = 0, enlam_ = 0, slam_ = 0, loglam_ = 0, b_ = 0, a_ = 0, invalpha_ = 0, vr_ = 0, log_invalpha_ = 0;
};

// `random_loggam` of NumPy's distributions (log-gamma by Stirling's series).
double NumpyLogGamma(double x);

}  // namespace scat::corrupt
