// laws.hpp: the parameters of the pair laws, shared by the systems that apply them (pair_update
// and contacts use the contact law; lubrication and contacts the dashpot constants; repulsion its own).
#pragma once

#include "engine/model/choices.hpp"

namespace model {

// Rolling and twisting resistance of a contact (physics.md 5.8): springs on the pair's relative
// rolling and twisting displacements, their forces kr abar psi and kw abar phi held at mu_r f_n and
// mu_w f_n, acting through the lever arm l = 2 a_i a_j / (a_i + a_j) as torques only.
struct RollingLaw {
    double mu_rolling = 0, kr = 0;    // kr, kw in the units of kt
    double mu_twisting = 0, kw = 0;
    bool rolling() const { return mu_rolling > 0; }
    bool twisting() const { return mu_twisting > 0; }
    bool any() const { return rolling() || twisting(); }
};

inline double rolling_arm(double ai, double aj) { return 2.0 * ai * aj / (ai + aj); }

struct ContactLaw {
    bool contacts = true;     // springs/dashpots exist at all
    bool friction = true;     // tangential spring exists (mu > 0)
    double kn = 1e4, kt = 5e3;
    double mu_static = 1, mu_dynamic = 1;
    FrictionLaw friction_law = FrictionLaw::coulomb;
    double critical_load = 0;   // F_CL in the force unit of the rate, F_0 (F_CL / F_H = critical_load / rate)
    double tangential_bound = 0;   // bounded: F_t,max in F_0 (F_t,max / F_H = tangential_bound / rate)
    double cohesion = 0;           // F_c, the adhesive normal force of a contact, in F_0 (physics.md 5.7)
    RollingLaw rolling;            // none unless the scene asks for it
    // Implicit springs (physics.md 8.5): a sliding contact whose slip turned against its spring
    // sticks again at the cone's edge, as it does at a resolved step, however long the step.
    bool restick_on_reversal = false;

    // The largest tangential spring force a contact with normal spring force fn (F_H) holds, at
    // F_CL / F_H = critical_force and F_t,max / F_H = bound: mu fn (Coulomb), mu (fn - F_CL) above
    // the critical load, no limit above it with infinite mu, 0 where the contact is frictionless
    // (fn <= F_CL); the bound itself under the bounded law.
    double tangential_limit(double mu, double fn, double critical_force, double bound = 0) const;
};

struct LubricationLaw {
    LubricationModel model = LubricationModel::tangential;
    double delta = 1e-3;        // gap regularisation
    double h_max = 0.5;         // lubrication cutoff (reduced gap)
    double zeta_contact = 40;   // dashpot normal constant: 4 kn t_c, or 1/delta - zeta_offset when t_c <= 0
    double ell_contact = 0;     // dashpot tangential constant ln(1/delta) - ell_offset (0 unless tangential)
    double zeta_offset = 0;     // continuous cutoff: zeta(h_max) and ell(h_max), taken from the gap
    double ell_offset = 0;      // functions and the dashpot constants; 0 with the sharp one
};

// What a scene chooses of lubrication and the contact dashpot (physics.md 5, 7.1); the law
// follows from it and the normal stiffness in use.
struct LubricationChoice {
    LubricationModel model = LubricationModel::tangential;
    double delta = 1e-3;
    double h_max = 0.5;
    double contact_relaxation_time = 1e-3;   // t_c; <= 0 selects zeta_c = 1/delta
    LubricationCutoff cutoff = LubricationCutoff::sharp;
};

// The law of `choice` at normal stiffness kn: the dashpot's zeta_c = 4 kn t_c.
LubricationLaw lubrication_law(const LubricationChoice& choice, double kn);

// The short-range exponential repulsion of physics.md 6: f_R = F_R(0) a_i a_j/(a_i + a_j)
// exp(-g/lambda) for g > 0, held at its contact value for g <= 0.
struct RepulsionLaw {
    double scale = 50;      // F_R(0) / F_H = 1 / rate
    double length = 0.02;   // lambda (a)
    RepulsionPrefactor prefactor = RepulsionPrefactor::derjaguin;

    // Magnitude for radii ai, aj and surface gap g (a).
    double force(double ai, double aj, double g) const;
    // Potential U(g) with f_R = -dU/dr (the force on j along +n is f_R).
    double potential(double ai, double aj, double g) const;
};

}  // namespace model
