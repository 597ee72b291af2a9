#include "model/laws.hpp"

#include <cmath>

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

}  // namespace model
