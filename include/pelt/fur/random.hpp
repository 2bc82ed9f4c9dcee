// pelt/fur/random.hpp - the fur module's small deterministic random source
// (SplitMix64, Steele, Lea, Flood 2014). Same bits on every compiler and
// standard library, for a given seed: no <random> distributions. O(1) per
// draw, allocates nothing.
#ifndef PELT_FUR_RANDOM_HPP
#define PELT_FUR_RANDOM_HPP

#include "pelt/core/config.hpp"

#include <cstdint>

PELT_NAMESPACE_BEGIN

class fur_random {
public:
    explicit fur_random(std::uint64_t seed = 0) noexcept : state_(seed) {}

    std::uint64_t next_u64() noexcept {
        std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    /// Uniform in [0, 1), 24 random bits (exact in float).
    float next_float() noexcept { return float(next_u64() >> 40) * (1.0f / 16777216.0f); }
    /// Uniform in [lo, hi).
    float uniform(float lo, float hi) noexcept { return lo + (hi - lo) * next_float(); }

private:
    std::uint64_t state_;
};

/// A seed for an independent stream `stream` of a user seed.
constexpr std::uint64_t fur_stream_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
    return seed * 0xD1B54A32D192ED03ull + (stream + 1) * 0x9E3779B97F4A7C15ull;
}

PELT_NAMESPACE_END

#endif  // PELT_FUR_RANDOM_HPP
