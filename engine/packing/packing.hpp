// packing.hpp: random overlap-free packings of mono- and bidisperse spheres (physics.md 12).
#pragma once

#include "engine/io/configuration.hpp"
#include "engine/io/scene.hpp"

#include <array>
#include <optional>
#include <string>

namespace packing {

// Box from N, phi, the size ratio and the aspect (physics.md 12).  Throws model::Error when
// the thinnest box edge is below twice `interaction_range` (suggesting a thicker aspect).
// Deterministic for a given seed; a surface gap between every pair for phi up to 0.60 or more.
io::Configuration generate_packing(const io::GeneratorSpec& spec, double interaction_range);

// The checks generate_packing makes before it relaxes anything (parameters, box edges against
// the interaction range): what `--check` runs.  Throws model::Error like generate_packing.
void check_generator(const io::GeneratorSpec& spec, double interaction_range);

// A box thinner than twice the interaction range, when a thicker aspect (the thin entries raised
// to a common round value) makes it fit: sets that aspect and returns the one-line note saying
// so.  Empty when the box fits, or when no aspect helps (check_generator then refuses it).
std::optional<std::string> thicken_thin_box(io::GeneratorSpec& spec, double interaction_range);

// Species numbers from the volume fractions (physics.md 12): N1 small spheres of radius 1 and
// N2 = N - N1 large ones of radius size_ratio, N1 = round(N b^3 (1-x) / (b^3 (1-x) + x)) with
// b = size_ratio and x = large_volume_fraction; monodisperse (b = 1) is N1 = N.  Throws
// model::Error for an invalid spec or when no small sphere would remain.
struct SpeciesCounts {
    int small = 0;  // N1, radius 1 (= a)
    int large = 0;  // N2, radius size_ratio
};
SpeciesCounts species_counts(const io::GeneratorSpec& spec);

// Box edges {Lx, Ly, Lz} in a: Lx:Ly:Lz = aspect, Lx Ly Lz = V_p / phi (physics.md 12).
std::array<double, 3> packing_box(const io::GeneratorSpec& spec);

}  // namespace packing
