// choices.hpp: the choices a scene makes among the model's laws and numerical methods
// (physics.md 14).  The scene (engine/io/scene.hpp) holds them; the systems act on them.
#pragma once

namespace model {

enum class FlowType { shear, extension, mixed };   // mixed: 0 <= beta3 < 1 (physics.md 2, 3.4)
// What a run holds fixed (physics.md 8.7): the rate, or the dissipative stress eps_dot kappa.
enum class Control { rate, stress };
enum class LubricationModel { none, normal, tangential };
// Where the lubrication stops at h_max (physics.md 4.2): with a jump (the paper's), or with its
// gap functions shifted to vanish there, so the mobility is continuous (what Brownian forces need).
enum class LubricationCutoff { sharp, continuous };
enum class Integrator { predictor_corrector, euler };
// How the contact springs enter a step (physics.md 8.5): their stiffness folded into the solve,
// or forces of the step's start state only (stable while kt M_t dt < 2).
enum class ContactIntegrator { implicit_springs, explicit_springs };
enum class RepulsionPrefactor { derjaguin, unit };
// The tangential law of a contact (physics.md 5.2, 5.5, 5.6): Coulomb with mu f_n; the critical-load
// model, frictionless while f_n <= F_CL and Coulomb with mu (f_n - F_CL) above, or with no limit;
// or a bound F_t,max on the tangential force whatever f_n.
enum class FrictionLaw { coulomb, critical_load, critical_load_infinite_mu, bounded };
// Either critical-load law: contacts below F_CL are frictionless, and F_CL sets the force unit
// when there is no repulsion (physics.md 5.5).
inline bool is_critical_load(FrictionLaw law)
{
    return law == FrictionLaw::critical_load || law == FrictionLaw::critical_load_infinite_mu;
}
// What kn = "auto" means (physics.md 8.6): a feedback on overlap and stretch targets, or the
// fixed rate rule auto_kn (engine/model/stiffness.hpp).
enum class AutoStiffness { feedback, rate };
enum class Ordering { automatic, amd, metis, cholmod };   // cholmod: CHOLMOD's own default choice
enum class Solver { direct, pcg, block_jacobi, incomplete_cholesky, automatic };

}  // namespace model
