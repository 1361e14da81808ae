// The brain's one seeded random generator (xoshiro256**). Its whole state is four
// 64-bit words, saved in BrainState, so a restored brain draws the same numbers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace flocke {

// Phi^-1 at the centres of 4,096 equal-probability bins (random.cpp; filled during static
// initialisation, so normal() must not be called from another static initialiser).
extern const std::array<float, 4096> kNormalQuantiles;

class Random {
 public:
  using State = std::array<std::uint64_t, 4>;

  explicit Random(std::uint64_t seed = 1) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    // splitmix64 spreads any seed (even 0) over the four state words.
    for (auto& word : state_) {
      seed += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      word = z ^ (z >> 31);
    }
  }

  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }

  // Uniform in [0, 1).
  float uniform() { return static_cast<float>(next_u64() >> 40) * 0x1.0p-24f; }
  float uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n), n > 0.
  std::uint32_t below(std::uint32_t n) {
    return static_cast<std::uint32_t>(((next_u64() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
  }
  bool bernoulli(float p) { return uniform() < p; }

  // Standard normal by table lookup: 12 random bits pick one of 4,096 equal-probability
  // quantiles of N(0, 1). Noise injection needs speed, not a continuous distribution;
  // tails reach +-3.5 sigma.
  float normal() { return kNormalQuantiles[next_u64() >> 52]; }

  // Fills `count` standard normals, five from each 64-bit draw.
  void fill_normal(float* out, std::size_t count) {
    std::size_t i = 0;
    for (; i + 5 <= count; i += 5) {
      const std::uint64_t bits = next_u64();
      out[i] = kNormalQuantiles[bits & 0xFFF];
      out[i + 1] = kNormalQuantiles[(bits >> 12) & 0xFFF];
      out[i + 2] = kNormalQuantiles[(bits >> 24) & 0xFFF];
      out[i + 3] = kNormalQuantiles[(bits >> 36) & 0xFFF];
      out[i + 4] = kNormalQuantiles[(bits >> 48) & 0xFFF];
    }
    for (std::uint64_t bits = next_u64(); i < count; ++i, bits >>= 12)
      out[i] = kNormalQuantiles[bits & 0xFFF];
  }

  const State& state() const { return state_; }
  void set_state(const State& state) { state_ = state; }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  State state_{};
};

}  // namespace flocke
