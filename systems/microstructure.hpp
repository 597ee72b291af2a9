// microstructure.hpp: the "observe" system (physics.md 11): pair distribution in the
// flow-plane slice (lab and d1/d2 frames), angular distribution of near contacts, and a
// scalar layer order.  Reads positions, radii, the cell, the flow and the pair list; writes
// world.microstructure.  Runs at output times, outside the step graph.
#pragma once

#include "components/cell.hpp"
#include "components/flow.hpp"
#include "components/microstructure.hpp"
#include "components/pairs.hpp"
#include "components/particles.hpp"
#include "components/world.hpp"

namespace systems {

// One frame of g(r1, r2): every ordered pair (i, j != i) and every periodic image of j with
// |r3| < slice and |r1|, |r2| <= range, in both frames.
void accumulate_pair_distribution(const components::Particles& particles, const components::Cell& cell,
                                  const components::Flow& flow, components::Microstructure& m);

// One frame of g_c(theta): pairs of the list with r < contact_factor (a_i + a_j), angle of
// the in-plane projection from d1 towards d2, each pair counted at theta and theta + pi.
void accumulate_contact_angles(const components::Pairs& pairs, const Eigen::VectorXd& radius,
                               const components::Flow& flow, components::Microstructure& m);

// max |sum_j exp(i k . x_j)| / N over reciprocal lattice vectors k of the cell in the flow
// plane with layer spacing 2 pi / |k| in [1.5a, 2.5a]: 1 for particles on lattice planes of
// that spacing, O(N^-1/2) for a disordered suspension.
double layer_order(const components::Particles& particles, const components::Cell& cell);

struct Observe {
    static constexpr std::string_view name = "observe";
    // Updates the layer order; adds a frame to the histograms when `accumulate`.
    void operator()(components::World& world, bool accumulate) const;
};

}  // namespace systems
