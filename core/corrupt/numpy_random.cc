// NumPy legacy RandomState distributions; see numpy_random.h.
#include "core/corrupt/numpy_random.h"

#include <cmath>

namespace scat::corrupt {

NumpyRandom::NumpyRandom(uint32_t seed) {
  // init_genrand, which `RandomState.seed(int)` uses.
  state_[0] = seed;
  for (int i = 1; i < kN; ++i)
    state_[i] = 1812433253U * (state_[i - 1] ^ (state_[i - 1] >> 30)) + static_cast<uint32_t>(i);
  pos_ = kN;
}

void NumpyRandom::Twist() {
  constexpr int kM = 397;
  constexpr uint32_t kUpper = 0x80000000U, kLower = 0x7fffffffU, kMatrix = 0x9908b0dfU;
  int i = 0;
  for (; i < kN - kM; ++i) {
    const uint32_t y = (state_[i] & kUpper) | (state_[i + 1] & kLower);
    state_[i] = state_[i + kM] ^ (y >> 1) ^ ((y & 1U) ? kMatrix : 0U);
  }
  for (; i < kN - 1; ++i) {
    const uint32_t y = (state_[i] & kUpper) | (state_[i + 1] & kLower);
    state_[i] = state_[i + (kM - kN)] ^ (y >> 1) ^ ((y & 1U) ? kMatrix : 0U);
  }
  const uint32_t y = (state_[kN - 1] & kUpper) | (state_[0] & kLower);
  state_[kN - 1] = state_[kM - 1] ^ (y >> 1) ^ ((y & 1U) ? kMatrix : 0U);
  pos_ = 0;
}

double NumpyRandom::Gauss() {
  if (has_gauss_) {
    has_gauss_ = false;
    return gauss_;
  }
  double x1, x2, r2;
  do {
    x1 = 2.0 * RandomSample() - 1.0;
    x2 = 2.0 * RandomSample() - 1.0;
    r2 = x1 * x1 + x2 * x2;
  } while (r2 >= 1.0 || r2 == 0.0);
  const double f = std::sqrt(-2.0 * std::log(r2) / r2);
  gauss_ = f * x1;
  has_gauss_ = true;
  return f * x2;
}

int64_t NumpyRandom::RandInt(int64_t low, int64_t high) {
  const uint64_t rng = static_cast<uint64_t>(high - low - 1);
  if (rng == 0) return low;
  if (rng <= 0xFFFFFFFFULL) {
    if (rng == 0xFFFFFFFFULL) return low + static_cast<int64_t>(NextUint32());
    uint32_t mask = static_cast<uint32_t>(rng);
    mask |= mask >> 1; mask |= mask >> 2; mask |= mask >> 4; mask |= mask >> 8; mask |= mask >> 16;
    uint32_t v;
    while ((v = (NextUint32() & mask)) > rng) {
    }
    return low + static_cast<int64_t>(v);
  }
  uint64_t mask = rng;
  mask |= mask >> 1; mask |= mask >> 2; mask |= mask >> 4; mask |= mask >> 8; mask |= mask >> 16;
  mask |= mask >> 32;
  uint64_t v;
  do {
    v = ((static_cast<uint64_t>(NextUint32()) << 32) | NextUint32()) & mask;
  } while (v > rng);
  return low + static_cast<int64_t>(v);
}

double NumpyLogGamma(double x) {
  static const double a[10] = {8.333333333333333e-02, -2.777777777777778e-03, 7.936507936507937e-04,
                               -5.952380952380952e-04, 8.417508417508418e-04, -1.917526917526918e-03,
                               6.410256410256410e-03, -2.955065359477124e-02, 1.796443723688307e-01,
                               -1.39243221690590e+00};
  if (x == 1.0 || x == 2.0) return 0.0;
  const int64_t n = x < 7.0 ? static_cast<int64_t>(7 - x) : 0;
  double x0 = x + n;
  const double x2 = (1.0 / x0) * (1.0 / x0);
  const double lg2pi = 1.8378770664093453e+00;
  double gl0 = a[9];
  for (int k = 8; k >= 0; k--) {
    gl0 *= x2;
    gl0 += a[k];
  }
  double gl = gl0 / x0 + 0.5 * lg2pi + (x0 - 0.5) * std::log(x0) - x0;
  if (x < 7.0) {
    for (int64_t k = 1; k <= n; k++) {
      gl -= std::log(x0 - 1.0);
      x0 -= 1.0;
    }
  }
  return gl;
}

PoissonSampler::PoissonSampler(double lam) : lam_(lam) {
  if (lam >= 10) {
    slam_ = std::sqrt(lam);
    loglam_ = std::log(lam);
    b_ = 0.931 + 2.53 * slam_;
    a_ = -0.059 + 0.02483 * b_;
    invalpha_ = 1.1239 + 1.1328 / (b_ - 3.4);
    vr_ = 0.9277 - 3.6224 / (b_ - 2);
    log_invalpha_ = std::log(invalpha_);
  } else {
    enlam_ = std::exp(-lam);
  }
}

int64_t PoissonSampler::Sample(NumpyRandom& rng) const {
  if (lam_ >= 10) {  // PTRS (Hörmann 1993)
    while (true) {
      const double U = rng.RandomSample() - 0.5;
      const double V = rng.RandomSample();
      const double us = 0.5 - std::fabs(U);
      const int64_t k = static_cast<int64_t>(std::floor((2 * a_ / us + b_) * U + lam_ + 0.43));
      if (us >= 0.07 && V <= vr_) return k;
      if (k < 0 || (us < 0.013 && V > us)) continue;
      if ((std::log(V) + log_invalpha_ - std::log(a_ / (us * us) + b_)) <=
          (-lam_ + k * loglam_ - NumpyLogGamma(k + 1)))
        return k;
    }
  }
  if (lam_ == 0) return 0;
  int64_t X = 0;
  double prod = 1.0;
  while (true) {
    prod *= rng.RandomSample();
    if (prod > enlam_) {
      X += 1;
    } else {
      return X;
    }
  }
}

int64_t NumpyRandom::Poisson(double lam) { return PoissonSampler(lam).Sample(*this); }

}  // namespace scat::corrupt
