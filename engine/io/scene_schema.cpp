#include "engine/io/scene_schema.hpp"

#include <array>
#include <sstream>

namespace io {

namespace {

constexpr std::array<SchemaKey, 75> keys{{
    {"run.flow", "string", "", "one of shear, extension, mixed",
     "shear | extension | mixed (required; mixed also needs beta3, 0 <= beta3 < 1)"},
    {"run.rate", "number", "", "rate > 0",
     "eps_dot / eps_dot0 > 0 (required under rate control); with physics.brownian the Peclet number, "
     "0 = rest (physics.md 16)"},
    {"run.strain", "number", "1.0", "strain > 0",
     "total strain gamma = 2 eps_dot t > 0"},
    {"run.beta3", "number", "", "0 <= beta3 < 1",
     "mixed flows only (required there): the vorticity parameter, 0 <= beta3 < 1"},
    {"run.control", "string", "", "one of rate, stress",
     "rate | stress: what the run holds (physics.md 8.7); unset: rate"},
    {"run.stress", "number", "", "stress > 0",
     "control = \"stress\" only, in place of rate: eps_dot kappa in F_R(0)/a^2, > 0"},
    {"run.stage.rate", "number", "", "",
     "a stage's rate, > 0; or its stress, not both"},
    {"run.stage.stress", "number", "", "",
     "a stage's held stress eps_dot kappa in F_R(0)/a^2, > 0, in place of its rate"},
    {"run.stage.strain", "number", "", "",
     "> 0"},
    {"run.stage.transient", "number", "", "",
     "strain discarded at the stage's start, 0 <= transient < strain; default half"},
    {"particles.config", "string", "", "",
     "a configuration file, relative to this scene's folder;"},
    {"particles.generator.n", "integer", "2000", "an integer with 2 <= n <= 10000000",
     "integer, 2 .. 10_000_000"},
    {"particles.generator.phi", "number", "0.54", "0 < phi < 0.74",
     "solid volume fraction, 0 < phi < 0.74"},
    {"particles.generator.size_ratio", "number", "1.0", "1 <= size_ratio <= 10",
     "a2/a1, 1 .. 10 (1 = monodisperse)"},
    {"particles.generator.large_volume_fraction", "number", "0.5", "0 <= large_volume_fraction <= 1",
     "phi2/phi, 0 .. 1"},
    {"particles.generator.aspect", "array", "[5, 5, 1]", "three numbers > 0",
     "Lx:Ly:Lz, three numbers > 0; raised when N is too small for it (a note says so)"},
    {"particles.generator.seed", "integer", "1", "an integer >= 0",
     "integer >= 0"},
    {"physics.lubrication", "string", "\"tangential\"", "one of none, normal, tangential",
     "none | normal | tangential"},
    {"physics.lub_regularisation", "number", "1e-3", "0 < lub_regularisation < 1",
     "delta, 0 < delta < 1"},
    {"physics.lub_max_gap", "number", "0.5", "0 < lub_max_gap <= 2",
     "h_max, 0 < h_max <= 2"},
    {"physics.lub_cutoff", "string", "\"auto\"", "one of auto, sharp, continuous",
     "sharp (the lubrication jumps to 0 at h_max) | continuous (shifted to vanish there; physics.md 4.2) | auto: continuous with brownian"},
    {"physics.drag", "number", "1.0", "drag > 0",
     "Stokes drag factor c_sd > 0"},
    {"physics.repulsion", "boolean", "true", "true or false",
     ""},
    {"physics.repulsion_length", "number", "0.02", "0 < repulsion_length <= 1",
     "lambda, 0 < lambda <= 1"},
    {"physics.repulsion_prefactor", "string", "\"derjaguin\"", "one of derjaguin, unit",
     "derjaguin | unit (physics.md 15.1)"},
    {"physics.contacts", "boolean", "true", "true or false",
     ""},
    {"physics.mu", "number", "1.0", "mu >= 0",
     ">= 0, sets mu_static = mu_dynamic; or give"},
    {"physics.mu_static", "number", "", "mu_static >= 0",
     "mu_static >= 0 and mu_dynamic <= mu_static instead"},
    {"physics.mu_dynamic", "number", "", "mu_dynamic >= 0",
     "(mu_dynamic defaults to mu_static)"},
    {"physics.friction", "string", "\"coulomb\"", "one of coulomb, critical-load, critical-load-infinite-mu, bounded",
     "coulomb | critical-load | critical-load-infinite-mu | bounded (physics.md 5.5, 5.6)"},
    {"physics.critical_load", "number", "1.0", "critical_load > 0",
     "F_CL in the rate's force unit (physics.md 5.5), > 0"},
    {"physics.max_tangential_force", "number", "1.0", "max_tangential_force > 0",
     "bounded: F_t,max in the rate's force unit (physics.md 5.6), > 0"},
    {"physics.cohesion", "number", "0.0", "cohesion >= 0",
     "F_c, adhesive normal force at contact, in the rate's force unit (physics.md 5.7), >= 0"},
    {"physics.mu_rolling", "number", "0.0", "mu_rolling >= 0",
     "rolling resistance: the rolling spring held at mu_r f_n (physics.md 5.8), >= 0, 0 = none"},
    {"physics.kr", "number or \"kt\"", "\"kt\"", "\"kt\" or a number > 0",
     "the rolling spring's stiffness: \"kt\" (the kt in use) or a number > 0"},
    {"physics.mu_twisting", "number", "0.0", "mu_twisting >= 0",
     "twisting resistance: the twisting spring held at mu_w f_n (physics.md 5.8), >= 0, 0 = none"},
    {"physics.kw", "number or \"kt\"", "\"kt\"", "\"kt\" or a number > 0",
     "the twisting spring's stiffness: \"kt\" (the kt in use) or a number > 0"},
    {"physics.brownian", "boolean", "false", "true or false",
     "thermal forces; the force unit F_0 is then kT / a and the rate the Peclet number (physics.md 16)"},
    {"physics.brownian_seed", "integer", "1", "an integer >= 0",
     "the thermal forces' random streams (physics.md 16), >= 0"},
    {"physics.repulsion_strength", "number", "1.0", "repulsion_strength > 0",
     "Brownian only: F_R(0) in F_0 = kT / a (physics.md 16), > 0"},
    {"physics.kn", "number or \"auto\"", "\"auto\"", "\"auto\" or a number > 0",
     "\"auto\" (physics.md 8.6) or a number > 0"},
    {"physics.kt", "number", "", "kt > 0",
     "> 0; unset = \"auto\" with kn \"auto\", else kn / 2"},
    {"physics.auto_stiffness", "string", "\"feedback\"", "one of feedback, rate",
     "kn \"auto\": feedback (kn, kt move to the targets) | rate (the rate rule, fixed)"},
    {"physics.overlap_target", "number", "0.003", "0 < overlap_target <= 0.1",
     "feedback: largest overlap of each window (a), 0 < target <= 0.1"},
    {"physics.stretch_target", "number", "0.0025", "0 < stretch_target <= 1",
     "feedback, kt \"auto\": largest spring stretch |xi| of each window (a), 0 < target <= 1"},
    {"physics.stiffness_window", "number", "", "stiffness_window > 0",
     "feedback: strain between adjustments, >= output.interval; unset = 0.1 or the interval if longer"},
    {"physics.stiffness_table", "string", "", "",
     "instead of kn, kt: rows \"rate kn kt\" (rates increasing, values > 0),"},
    {"physics.contact_relaxation_time", "number", "1e-3", "",
     "t_c; <= 0 selects zeta_c = 1/delta"},
    {"numerics.integrator", "string", "\"predictor-corrector\"", "one of predictor-corrector, euler",
     "predictor-corrector | euler"},
    {"numerics.contact_integrator", "string", "\"implicit\"", "one of implicit, explicit",
     "implicit (spring stiffness in the solve, stable at any kn, kt, dt)"},
    {"numerics.spring_dt_bound", "number or \"auto\"", "\"auto\"", "\"auto\" or a number in [0, 1000] (0: no bound)",
     "dt <= bound / (kt M_t) (physics.md 8.5), 0 .. 1000, 0 = none;"},
    {"numerics.stick_slip_iterations", "integer", "8", "an integer with 0 <= stick_slip_iterations <= 50",
     "implicit springs: re-solves of a stage while a contact's stick/slip state changes, 0 .. 50"},
    {"numerics.disp_max", "number", "1e-3", "0 < disp_max <= 0.1",
     "max non-affine displacement per step, 0 < d <= 0.1"},
    {"numerics.dt_min", "number", "0.0", "dt_min >= 0",
     "clamps on the adaptive step (strain), >= 0; 0 = none"},
    {"numerics.dt_max", "number", "2e-4", "dt_max >= 0",
     "the converged step above thickening (docs/performance.md); 0 = none"},
    {"numerics.fixed_dt", "number", "", "fixed_dt > 0",
     "> 0: a constant step instead of the adaptive rule"},
    {"numerics.skin", "number", "0.2", "0 < skin <= 2",
     "Verlet skin, 0 < skin <= 2; changes the cost, not the physics"},
    {"numerics.threads", "integer", "0", "an integer with 0 <= threads <= 4096",
     "0 = all cores, up to 4096"},
    {"numerics.ordering", "string", "\"auto\"", "one of auto, amd, metis, cholmod",
     "auto (= metis) | amd | metis | cholmod (its own default choice)"},
    {"numerics.solver", "string", "\"auto\"", "one of direct, pcg, block-jacobi, incomplete-cholesky, auto",
     "auto (incomplete-cholesky, or pcg after a solve past switch_iterations)"},
    {"numerics.solver_tolerance", "number", "1e-4", "0 < solver_tolerance <= 0.001",
     "iterative solvers: relative residual, 0 < tol <= 1e-3 (1e-10: solver-exact)"},
    {"numerics.refactor_iterations", "integer", "8", "an integer with 1 <= refactor_iterations <= 1000",
     "pcg: refactorise after a solve needing more iterations, 1..1000"},
    {"numerics.switch_iterations", "integer or \"auto\"", "\"auto\"", "\"auto\" or an integer in [1, 5000]",
     "auto: incomplete-cholesky iterations that switch to pcg until the next rebuild, 1..5000, or \"auto\" (by cost)"},
    {"numerics.elide", "boolean", "true", "true or false",
     "solve translations only when no torque can arise (squeeze-only, frictionless)"},
    {"numerics.max_overlap", "number", "0.1", "0 < max_overlap <= 1",
     "stop (exit 4) when an overlap exceeds this fraction of the smaller radius, 0 < x <= 1"},
    {"output.dir", "string", "\"run\"", "",
     "the run folder"},
    {"output.interval", "number", "0.01", "interval > 0",
     "time-series cadence (strain) > 0"},
    {"output.snapshot_interval", "number", "1.0", "snapshot_interval >= 0",
     "snapshot cadence (strain) >= 0; 0 = none"},
    {"output.gsd", "boolean", "false", "true or false",
     "the snapshots also as snapshots.gsd (HOOMD-blue's schema; needs snapshot_interval > 0)"},
    {"output.transient", "number", "", "transient >= 0",
     "strain discarded before averaging, 0 <= transient < strain; unset = half the strain"},
    {"output.overwrite", "boolean", "false", "true or false",
     "refuse to write into an existing run folder"},
    {"output.microstructure", "boolean", "true", "true or false",
     "g(r1, r2) and g_c(theta) over the averaging window"},
    {"output.gr_bin", "number", "0.05", "0 < gr_bin <= 1",
     "g(r1, r2) bin side (a), 0 < bin <= 1"},
    {"output.gr_range", "number", "6.0", "0 < gr_range <= 50",
     "|r1|, |r2| <= range (a), 0 < range <= 50"},
    {"output.checkpoint_interval", "number", "1.0", "checkpoint_interval >= 0",
     "strain between checkpoints (checkpoint.bin, previous kept); 0 = none"}
}};

}  // namespace

std::span<const SchemaKey> scene_schema() { return keys; }

std::string scene_schema_text()
{
    std::ostringstream o;
    std::string_view section;
    for (const auto& k : keys) {
        const auto dot = k.key.rfind('.');
        const std::string_view here = k.key.substr(0, dot), name = k.key.substr(dot + 1);
        if (here != section) {
            o << (section.empty() ? "" : "\n") << (here == "run.stage" ? "[[run.stage]]" : "[" + std::string(here) + "]")
              << "\n";
            section = here;
        }
        o << "  " << name << " (" << k.type << ")";
        if (!k.default_value.empty()) o << " = " << k.default_value;
        if (!k.expected.empty()) o << "; " << k.expected;
        o << "\n      " << k.doc << "\n";
    }
    return o.str();
}

}  // namespace io
