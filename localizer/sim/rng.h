#pragma once

#include <cmath>
#include <cstdint>

namespace rl::sim {

// A small, portable pseudo-random generator (xoshiro256**, seeded by splitmix64) with its own
// uniform and normal draws. std::normal_distribution differs between standard libraries, and the
// simulator promises the same bytes for the same seed everywhere, so it does not use <random>.
// `stream` separates independent streams of one seed (radar j, GNSS, map errors, ...): changing
// how many numbers one component draws does not change the others.
class Rng {
 public:
  explicit Rng(uint64_t seed, uint64_t stream = 0) {
    uint64_t x = seed * 0x9E3779B97F4A7C15ull + stream * 0xD1B54A32D192ED03ull + 0x2545F4914F6CDD1Dull;
    for (auto& s : state_) s = SplitMix(&x);
  }

  uint64_t Next() {
    const uint64_t result = Rotl(state_[1] * 5, 7) * 9;
    const uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = Rotl(state_[3], 45);
    return result;
  }

  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n).
  int UniformInt(int n) { return n <= 0 ? 0 : static_cast<int>(Uniform() * n) % n; }
  bool Bernoulli(double p) { return Uniform() < p; }

  // Standard normal by Box-Muller (both values used).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = Uniform();
    while (u1 <= 1e-300) u1 = Uniform();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

  // Poisson count (Knuth for small means, normal approximation above 30).
  int Poisson(double mean) {
    if (mean <= 0.0) return 0;
    if (mean > 30.0) {
      const double n = std::round(Normal(mean, std::sqrt(mean)));
      return n < 0.0 ? 0 : static_cast<int>(n);
    }
    const double limit = std::exp(-mean);
    double p = Uniform();
    int k = 0;
    while (p > limit) {
      p *= Uniform();
      ++k;
    }
    return k;
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t SplitMix(uint64_t* x) {
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  uint64_t state_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// A first-order Gauss-Markov process (slowly varying error): correlation time tau_s,
// stationary standard deviation sigma.
class GaussMarkov {
 public:
  GaussMarkov(double sigma, double tau_s) : sigma_(sigma), tau_s_(tau_s) {}
  void Start(Rng* rng) { value_ = rng->Normal(0.0, sigma_); }
  double Step(double dt_s, Rng* rng) {
    const double phi = std::exp(-dt_s / tau_s_);
    value_ = phi * value_ + sigma_ * std::sqrt(1.0 - phi * phi) * rng->Normal();
    return value_;
  }
  double value() const { return value_; }

 private:
  double sigma_;
  double tau_s_;
  double value_ = 0.0;
};

}  // namespace rl::sim
