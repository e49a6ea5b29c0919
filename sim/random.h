#pragma once
// Deterministic random numbers for the simulator. A recording must be the
// same bytes for the same seed on every machine and standard library, so the
// distributions are our own (std::normal_distribution and friends are
// implementation-defined); only std::mt19937_64, whose output the standard
// fixes, is taken from the library.

#include <cstdint>
#include <random>

namespace vlp::sim {

// SplitMix64 finaliser: turns (seed, stream id) into well-separated seeds so
// every purpose (LED phases, yaw noise, frame k's noise ...) draws from its
// own stream and adding draws to one does not shift the others.
std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream_id);

// Stream ids of the simulator's independent random streams.
enum class RandomStreamId : std::uint64_t {
  kLedPhases = 1,
  kCalibrationError = 2,
  kYawNoise = 3,
  kOdomNoise = 4,
  kSlamNoise = 5,
  kScenario = 6,
  kNoiseTables = 7,
  kFrameBase = 1u << 20,  // frame k uses kFrameBase + k
};

class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed) : engine_(seed) {}
  RandomStream(std::uint64_t seed, RandomStreamId id) : engine_(mix_seed(seed, static_cast<std::uint64_t>(id))) {}
  RandomStream(std::uint64_t seed, std::uint64_t stream_id) : engine_(mix_seed(seed, stream_id)) {}

  std::uint64_t next_u64() { return engine_(); }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal by the Box-Muller transform (both outputs used).
  double normal();
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// xoshiro256** (Blackman and Vigna): a small, fast generator for per-pixel
// noise, where mt19937_64's state (2.5 kB) and speed would dominate.
class FastRandom {
 public:
  explicit FastRandom(std::uint64_t seed);
  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace vlp::sim
