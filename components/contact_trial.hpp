// contact_trial.hpp: the stick/slip state a solve assumes for each contact while the stick-slip
// iteration of one solve stage runs (physics.md 8.5); inactive outside it, so every other reader
// of the contact law sees the pair state alone.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace components {

struct ContactTrial {
    bool active = false;                 // the contact forces take sliding and spring from here
    std::vector<std::uint8_t> sliding;   // per pair: the state the next solve assumes
    Eigen::Matrix3Xd spring;             // per pair: the spring whose force, with the stiffness below about
                                         // the solve's velocities, gives the trial's force (sticking: the
                                         // linearisation's base; sliding: about the cone's edge)
    Eigen::Matrix3Xd direction;          // per pair: a sliding contact's direction (unit, tangent), else 0
    std::vector<double> stiffness;       // per pair: a sliding contact's stiffness across its direction
    // Per pair: the last pass changed what the contact forces take from the trial (its state, spring,
    // or as it slides its direction and stiffness), so its loads and blocks change; no other pair's do.
    std::vector<std::uint8_t> touched;
    bool partial = false;                // the next contact forces and assembly redo the touched pairs only
    // Cumulative over the run: re-solves, and contacts whose state changed between two solves.
    std::uint64_t resolves = 0, changes = 0;
};

}  // namespace components
