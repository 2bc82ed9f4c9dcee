// pelt/wrinkles/rng.hpp - the small deterministic random source the wrinkle
// module uses for jittered points, furrow deviations and random band sizes.
//
// Technique: splitmix64 (Steele, Lea, Flood, "Fast splittable pseudorandom
// number generators", OOPSLA 2014). Same sequence on every platform and
// standard library (no <random> distributions). O(1) per draw, no allocation.
#ifndef PELT_WRINKLES_RNG_HPP
#define PELT_WRINKLES_RNG_HPP

#include "pelt/core/config.hpp"

#include <cstdint>

PELT_NAMESPACE_BEGIN

class wrinkle_rng {
public:
    explicit wrinkle_rng(std::uint64_t seed = 1) noexcept : state_(seed) {}
    std::uint64_t next() noexcept {
        std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    /// Uniform in [0, 1) with 53 random bits.
    double uniform() noexcept { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
    /// Uniform in [lo, hi).
    double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }

private:
    std::uint64_t state_;
};

PELT_NAMESPACE_END

#endif  // PELT_WRINKLES_RNG_HPP
