// scene.hpp: a validated description of one run (design.md 7).  Every value here has been
// checked by the parser (engine/io/scene_parser.cpp); defaults are those of physics.md 14.
// Units: lengths in a, time and strain in 1/gamma_dot_ref (hydrodynamic units, physics.md 1),
// forces and stiffnesses in F_H unless said otherwise; `rate` is eps_dot / eps_dot0.
#pragma once

#include "components/stiffness.hpp"
#include "engine/model/choices.hpp"
#include "engine/model/laws.hpp"
#include "engine/model/stiffness.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace io {

struct GeneratorSpec {
    int n = 2000;                      // number of particles, >= 2 (physics.md 14)
    double phi = 0.54;                 // solid volume fraction, (0, 0.74)
    double size_ratio = 1.0;           // a2/a1 >= 1; 1 is monodisperse
    double large_volume_fraction = 0.5;  // phi2/phi, in [0, 1] (equal phi1 = phi2 by default)
    std::array<double, 3> aspect{5, 5, 1};  // Lx:Ly:Lz
    std::uint64_t seed = 1;
};

struct ParticlesSpec {
    std::optional<std::string> config;        // configuration file (plain text, engine/io/configuration.hpp)
    std::optional<GeneratorSpec> generator;   // exactly one of config / generator is set
};

struct PhysicsSpec {
    model::LubricationModel lubrication = model::LubricationModel::tangential;
    double lub_regularisation = 1e-3;  // delta > 0
    double lub_max_gap = 0.5;          // h_max > 0
    std::optional<model::LubricationCutoff> lub_cutoff;   // unset = "auto": continuous with brownian, else sharp
    double drag = 1.0;                 // c_sd > 0
    bool repulsion = true;
    double repulsion_length = 0.02;    // lambda > 0 (a)
    model::RepulsionPrefactor repulsion_prefactor = model::RepulsionPrefactor::derjaguin;
    bool contacts = true;              // normal springs and dashpots
    double mu_static = 1.0;            // >= 0; 0 switches friction off
    double mu_dynamic = 1.0;           // >= 0, <= mu_static
    model::FrictionLaw friction = model::FrictionLaw::coulomb;   // physics.md 5.2, 5.4
    double critical_load = 1.0;        // F_CL in the rate's force unit F_0 (physics.md 1, 5.5), > 0
    double max_tangential_force = 1.0; // bounded: F_t,max in the rate's force unit F_0 (physics.md 5.6), > 0
    double cohesion = 0.0;             // F_c, adhesive normal force at contact, in F_0 (physics.md 5.7), >= 0
    double mu_rolling = 0.0;           // rolling resistance, held at mu_r f_n (physics.md 5.8), >= 0; 0 = none
    std::optional<double> kr;          // its spring stiffness in the units of kt, > 0; unset = "kt", the kt in use
    double mu_twisting = 0.0;          // twisting resistance, held at mu_w f_n (physics.md 5.8), >= 0; 0 = none
    std::optional<double> kw;          // its spring stiffness, > 0; unset = "kt"
    bool brownian = false;             // thermal forces; then F_0 = kT / a and the rate is the Peclet number (physics.md 16)
    std::uint64_t brownian_seed = 1;   // the thermal forces' random streams
    double repulsion_strength = 1.0;   // F_R(0) in F_0: 1 (the unit) unless Brownian forces set it, > 0
    std::optional<double> kn;          // F_H; unset = automatic from the rate (auto_kn)
    std::optional<double> kt;          // F_H; unset = kn / 2
    std::optional<std::string> stiffness_table;  // kn, kt above came from this file's row of the rate
    model::AutoStiffness auto_stiffness = model::AutoStiffness::feedback;  // the meaning of kn = "auto"
    double overlap_target = 0.003;     // feedback: largest overlap of a window's output states (a), (0, 0.1]
    double stretch_target = 0.0025;    // feedback with kt "auto" too: largest spring stretch |xi| (a), (0, 1]
    double stiffness_window = 0.1;     // feedback: strain between adjustments, >= output.interval
    double contact_relaxation_time = 1e-3;  // t_c (1/gamma_dot_ref); <= 0 selects zeta_c = 1/delta
};

struct NumericsSpec {
    model::Integrator integrator = model::Integrator::predictor_corrector;
    model::ContactIntegrator contact_integrator = model::ContactIntegrator::implicit_springs;
    std::optional<double> spring_dt_bound;  // dt <= bound / Lambda (physics.md 8.5), >= 0, 0 = none;
                                            // unset = "auto": auto_spring_dt_bound(contact_integrator,
                                            // stick_slip_iterations)
    int stick_slip_iterations = 8;     // implicit springs: re-solves per solve stage while a contact's Coulomb
                                       // state differs from the one the solve assumed, 0..50 (physics.md 8.5)
    double disp_max = 1e-3;            // max non-affine displacement per step (a), > 0
    double dt_min = 0.0;               // optional clamps on the adaptive step (strain)
    double dt_max = 2e-4;              // 0 = no clamp; 2e-4: the largest step the convergence study of
                                       // docs/performance.md does not reject above thickening
    std::optional<double> fixed_dt;    // constant step (tests); disables the adaptive rule
    double skin = 0.2;                 // Verlet skin (a), > 0; cheapest measured (docs/performance.md)
    int threads = 0;                   // 0 = all cores
    model::Ordering ordering = model::Ordering::automatic;
    model::Solver solver = model::Solver::automatic; // direct: factorise every solve; pcg: CG preconditioned by an older factor;
                                       // block_jacobi: CG preconditioned by the diagonal blocks (large N);
                                       // automatic: block_jacobi, or pcg until the next neighbour rebuild
                                       // once a block-Jacobi solve needs more than the switch
    double solver_tolerance = 1e-4;    // pcg, block_jacobi: relative residual ||R x - b|| / ||b||, 0 < tol <= 1e-3
    int refactor_iterations = 8;       // pcg: refactorise after a solve needing more iterations, 1..1000
    int switch_iterations = 0;         // automatic: the block-Jacobi iterations that switch to pcg, 1..5000;
                                       // 0 = "auto": where the factor path costs less (solve.hpp)
    bool elide = true;                 // drop what the scene cannot need (rotations without torques)
    double max_overlap = 0.1;          // stop when a contact overlap exceeds this fraction of the smaller radius, (0, 1]
};

struct OutputSpec {
    std::string dir = "run";           // run folder
    double interval = 0.01;            // time-series cadence (strain)
    double snapshot_interval = 1.0;    // extended XYZ cadence (strain); 0 = none
    bool gsd = false;                  // the snapshots also as snapshots.gsd (HOOMD-blue's schema)
    std::optional<double> transient;   // strain discarded before averaging; unset = half the run
    bool overwrite = false;
    bool microstructure = true;        // g(r1, r2), g_c(theta) over the averaging window (physics.md 11)
    double gr_bin = 0.05;              // g(r1, r2) bin side (a), 0 < bin <= 1
    double gr_range = 6.0;             // |r1|, |r2| <= range (a), 0 < range <= 50
    double checkpoint_interval = 1.0;  // strain between checkpoints (checkpoint.bin); 0 = none
};

// One stage of a sequence ([[run.stage]]): a rate or a stress held for a strain.
struct Stage {
    model::Control control = model::Control::rate;
    double value = 0;                  // rate eps_dot/eps_dot0, or stress eps_dot kappa in F_R(0)/a^2; > 0
    double strain = 0;                 // > 0, a whole number of output intervals
    std::optional<double> transient;   // strain discarded at the stage's start; unset = half the stage
};

struct Scene {
    std::string source = "<default>";  // file the scene came from (for messages)
    model::FlowType flow = model::FlowType::shear;
    model::Control control = model::Control::rate;
    double rate = 0.02;                // eps_dot / eps_dot0 > 0; under stress control the rate the run
                                       // starts from (stress_start_rate), which the first solve replaces
    double stress = 0;                 // control = stress: the target eps_dot kappa in F_R(0)/a^2 > 0
    double strain = 1.0;               // total strain gamma = 2 eps_dot t > 0 (a sequence: its stages' sum)
    std::vector<Stage> stages;         // a sequence; empty: one stage of (control, rate or stress, strain)
    double beta3 = 0.0;                // flow = mixed only: the vorticity parameter, 0 <= beta3 < 1
    ParticlesSpec particles;
    PhysicsSpec physics;
    NumericsSpec numerics;
    OutputSpec output;
};

// The stages a run steps through: the scene's sequence, or one stage of its control.
std::vector<Stage> run_stages(const Scene& scene);

// Whether the feedback of physics.md 8.6 moves kn (kn "auto" with auto_stiffness = "feedback")
// and kt (kt "auto" as well).
bool kn_feedback(const Scene& scene);
bool kt_feedback(const Scene& scene);
// The spring-rate bound on dt a scene runs with (model::auto_spring_dt_bound unless set).
double resolved_spring_dt_bound(const Scene& scene);

// The resolved stiffnesses of a scene: with the feedback on, those it starts from.
double resolved_kn(const Scene& scene);
double resolved_kt(const Scene& scene);

// The model's laws of a scene, built from it in this one place.
model::LubricationChoice lubrication_choice(const PhysicsSpec& physics);
model::LubricationLaw make_lubrication_law(const PhysicsSpec& physics, double kn);
model::StiffnessFeedback stiffness_feedback(const Scene& scene);
// The stiffnesses a scene starts from, with an empty first window.
components::ContactStiffness initial_stiffness(const Scene& scene);

}  // namespace io
