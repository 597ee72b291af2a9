// random_stream.hpp: Gaussian numbers from a counter-based generator (Random123's Philox4x64),
// addressed rather than drawn in sequence: the numbers of (seed; step, stream, entity, block) are
// a pure function of those integers.  Any thread may draw any entity's numbers in any order, so one
// and two threads give the same trajectory, and a run resumed from a checkpoint at step k draws
// exactly what the uninterrupted run drew there (physics.md 16).
#pragma once

#include <Random123/boxmuller.hpp>
#include <Random123/philox.h>

#include <array>
#include <cstdint>

namespace model {

// The streams of one run; each entity (a particle, a pair named by its particles) has its own.
enum class RandomStream : std::uint64_t { particle = 1, pair = 2 };

class RandomNumbers {
public:
    explicit RandomNumbers(std::uint64_t seed) : key_{{seed, 0x73757370666c6f77ULL}} {}   // "suspflow"

    // Four standard normal numbers: block `block` of entity (first, second) of `stream` at `step`.
    std::array<double, 4> normals(std::uint64_t step, RandomStream stream, std::uint64_t first, std::uint64_t second,
                                  std::uint32_t block) const
    {
        const r123::Philox4x64::ctr_type counter{
            {step, (static_cast<std::uint64_t>(stream) << 32) | block, first, second}};
        const auto bits = r123::Philox4x64{}(counter, key_);
        const auto a = r123::boxmuller(bits[0], bits[1]);
        const auto b = r123::boxmuller(bits[2], bits[3]);
        return {a.x, a.y, b.x, b.y};
    }

    // n <= 12 standard normal numbers of entity (first, second) into out[0..n).
    template <class Out>
    void fill(std::uint64_t step, RandomStream stream, std::uint64_t first, std::uint64_t second, int n, Out& out) const
    {
        for (int b = 0; 4 * b < n; ++b) {
            const auto z = normals(step, stream, first, second, static_cast<std::uint32_t>(b));
            for (int k = 0; k < 4 && 4 * b + k < n; ++k) out[4 * b + k] = z[static_cast<std::size_t>(k)];
        }
    }

private:
    r123::Philox4x64::key_type key_;
};

}  // namespace model
