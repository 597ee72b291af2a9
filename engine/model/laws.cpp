#include "engine/model/laws.hpp"

#include "engine/model/resistance_functions.hpp"

#include <cmath>
#include <limits>

namespace model {

double RepulsionLaw::force(double ai, double aj, double g) const
{
    const double pre = prefactor == RepulsionPrefactor::derjaguin ? ai * aj / (ai + aj) : 1.0;
    return scale * pre * (g > 0 ? std::exp(-g / length) : 1.0);
}

double RepulsionLaw::potential(double ai, double aj, double g) const
{
    // Integral of f over r from r to infinity (cut-off ignored); linear continuation in overlap.
    const double pre = prefactor == RepulsionPrefactor::derjaguin ? ai * aj / (ai + aj) : 1.0;
    return g > 0 ? scale * pre * length * std::exp(-g / length) : scale * pre * (length - g);
}

double ContactLaw::tangential_limit(double mu, double fn, double critical_force, double bound) const
{
    if (friction_law == FrictionLaw::coulomb) return mu * fn;
    if (friction_law == FrictionLaw::bounded) return bound;
    if (fn <= critical_force) return 0.0;
    if (friction_law == FrictionLaw::critical_load_infinite_mu) return std::numeric_limits<double>::infinity();
    return mu * (fn - critical_force);
}

LubricationLaw lubrication_law(const LubricationChoice& choice, double kn)
{
    LubricationLaw law;
    law.model = choice.model;
    law.delta = choice.delta;
    law.h_max = choice.h_max;
    const double tc = choice.contact_relaxation_time;
    const bool tangential = law.model == LubricationModel::tangential;
    if (choice.cutoff == LubricationCutoff::continuous && law.model != LubricationModel::none) {
        law.zeta_offset = resistance::gap_zeta(law.h_max, law.delta);
        law.ell_offset = tangential ? resistance::gap_ell(law.h_max, law.delta) : 0.0;
    }
    // With t_c <= 0 the dashpot continues the lubrication at h -> 0, shifted as it is.
    law.zeta_contact = tc > 0 ? 4.0 * kn * tc : 1.0 / law.delta - law.zeta_offset;
    law.ell_contact = tangential ? std::log(1.0 / law.delta) - law.ell_offset : 0.0;
    return law;
}

}  // namespace model
