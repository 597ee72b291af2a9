// scene_parser_test.cpp: the TOML scene parser (engine/io/scene_parser.cpp): one test per kind
// of bad input, each checking the whole one-line message (file, line, key, value, range),
// plus defaults, overrides, the scene_to_toml round trip and the shipped example scenes.
#include "engine/model/error.hpp"
#include "engine/io/scene_parser.hpp"
#include "engine/model/units.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using io::Scene;

const std::string source_dir = SUSPFLOW_SOURCE_DIR;

// Five lines: a valid scene the tests append to, so line numbers below start at 6.
const std::string base = R"([run]
flow = "shear"
rate = 0.02
[particles.generator]
n = 100
)";

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {})
{
    try {
        io::parse_scene_text(text, "scene.toml", overrides);
    } catch (const model::Error& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.find('\n'), std::string::npos) << "message is not one line: " << msg;
        return msg;
    }
    ADD_FAILURE() << "no error for:\n" << text;
    return {};
}

std::string read_text(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void expect_same_scene(const Scene& a, const Scene& b)
{
    EXPECT_EQ(a.flow, b.flow);
    EXPECT_EQ(a.rate, b.rate);
    EXPECT_EQ(a.strain, b.strain);
    EXPECT_EQ(a.control, b.control);
    EXPECT_EQ(a.stress, b.stress);
    ASSERT_EQ(a.stages.size(), b.stages.size());
    for (std::size_t k = 0; k < a.stages.size(); ++k) {
        EXPECT_EQ(a.stages[k].control, b.stages[k].control);
        EXPECT_EQ(a.stages[k].value, b.stages[k].value);
        EXPECT_EQ(a.stages[k].strain, b.stages[k].strain);
        EXPECT_EQ(a.stages[k].transient, b.stages[k].transient);
    }
    EXPECT_EQ(a.particles.config, b.particles.config);
    ASSERT_EQ(a.particles.generator.has_value(), b.particles.generator.has_value());
    if (a.particles.generator) {
        const auto &g = *a.particles.generator, &h = *b.particles.generator;
        EXPECT_EQ(g.n, h.n);
        EXPECT_EQ(g.phi, h.phi);
        EXPECT_EQ(g.size_ratio, h.size_ratio);
        EXPECT_EQ(g.large_volume_fraction, h.large_volume_fraction);
        EXPECT_EQ(g.aspect, h.aspect);
        EXPECT_EQ(g.seed, h.seed);
    }
    const auto &p = a.physics, &q = b.physics;
    EXPECT_EQ(p.lubrication, q.lubrication);
    EXPECT_EQ(p.lub_regularisation, q.lub_regularisation);
    EXPECT_EQ(p.lub_max_gap, q.lub_max_gap);
    EXPECT_EQ(p.drag, q.drag);
    EXPECT_EQ(p.repulsion, q.repulsion);
    EXPECT_EQ(p.repulsion_length, q.repulsion_length);
    EXPECT_EQ(p.repulsion_prefactor, q.repulsion_prefactor);
    EXPECT_EQ(p.contacts, q.contacts);
    EXPECT_EQ(p.mu_static, q.mu_static);
    EXPECT_EQ(p.mu_dynamic, q.mu_dynamic);
    EXPECT_EQ(p.friction, q.friction);
    EXPECT_EQ(p.critical_load, q.critical_load);
    EXPECT_EQ(p.max_tangential_force, q.max_tangential_force);
    EXPECT_EQ(p.cohesion, q.cohesion);
    EXPECT_EQ(p.brownian, q.brownian);
    EXPECT_EQ(p.brownian_seed, q.brownian_seed);
    EXPECT_EQ(p.repulsion_strength, q.repulsion_strength);
    EXPECT_EQ(p.kn, q.kn);
    EXPECT_EQ(p.kt, q.kt);
    EXPECT_EQ(p.contact_relaxation_time, q.contact_relaxation_time);
    EXPECT_EQ(p.auto_stiffness, q.auto_stiffness);
    EXPECT_EQ(p.overlap_target, q.overlap_target);
    EXPECT_EQ(p.stretch_target, q.stretch_target);
    EXPECT_EQ(p.stiffness_window, q.stiffness_window);
    const auto &n = a.numerics, &m = b.numerics;
    EXPECT_EQ(n.integrator, m.integrator);
    EXPECT_EQ(n.contact_integrator, m.contact_integrator);
    EXPECT_EQ(n.spring_dt_bound, m.spring_dt_bound);
    EXPECT_EQ(n.disp_max, m.disp_max);
    EXPECT_EQ(n.dt_min, m.dt_min);
    EXPECT_EQ(n.dt_max, m.dt_max);
    EXPECT_EQ(n.fixed_dt, m.fixed_dt);
    EXPECT_EQ(n.skin, m.skin);
    EXPECT_EQ(n.threads, m.threads);
    EXPECT_EQ(n.ordering, m.ordering);
    const auto &o = a.output, &r = b.output;
    EXPECT_EQ(o.dir, r.dir);
    EXPECT_EQ(o.interval, r.interval);
    EXPECT_EQ(o.snapshot_interval, r.snapshot_interval);
    EXPECT_EQ(o.transient, r.transient);
    EXPECT_EQ(o.overwrite, r.overwrite);
}

void expect_round_trip(const Scene& s)
{
    const std::string text = io::scene_to_toml(s);
    SCOPED_TRACE(text);
    expect_same_scene(io::parse_scene_text(text, "echo.toml"), s);
}

// ---------------------------------------------------------------- kinds of error

TEST(SceneParser, UnknownKeyNamesTheLineAndTheAllowedKeys)
{
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrte = 0.02\n"),
              "scene.toml:3: unknown key run.rte (allowed in [run]: flow, rate, strain, beta3, control, stress, stage)");
    EXPECT_EQ(error_of(base + "[physics]\nfriction_model = 1\n"),
              "scene.toml:7: unknown key physics.friction_model (allowed in [physics]: lubrication, "
              "lub_regularisation, lub_max_gap, lub_cutoff, drag, repulsion, repulsion_length, repulsion_prefactor, "
              "contacts, mu, mu_static, mu_dynamic, friction, critical_load, max_tangential_force, cohesion, "
              "mu_rolling, kr, mu_twisting, kw, brownian, brownian_seed, repulsion_strength, kn, kt, "
              "stiffness_table, auto_stiffness, overlap_target, "
              "stretch_target, stiffness_window, contact_relaxation_time)");
    // The first unknown key in file order, not in alphabetical order.
    EXPECT_EQ(error_of(base + "[output]\nzz = 1\naa = 2\n").substr(0, 37),
              "scene.toml:7: unknown key output.zz (");
    EXPECT_EQ(error_of(base + "rate = 1\n"),
              "scene.toml:6: unknown key particles.generator.rate (allowed in [particles.generator]: n, phi, "
              "size_ratio, large_volume_fraction, aspect, seed)");
}

TEST(SceneParser, UnknownTableIsAnError)
{
    EXPECT_EQ(error_of(base + "[phyiscs]\nmu = 1\n"),
              "scene.toml:6: unknown table [phyiscs] (allowed tables: run, particles, physics, numerics, output)");
    EXPECT_EQ(error_of(base + "[physics.friction_model]\nmu = 1\n").substr(0, 75),
              "scene.toml:6: unknown table [physics.friction_model] (allowed in [physics]:");
    EXPECT_EQ(error_of("top = 1\n" + base),
              "scene.toml:1: unknown key top (allowed tables: run, particles, physics, numerics, output)");
}

TEST(SceneParser, WrongTypeNamesTheTypeValueAndExpectation)
{
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = \"fast\"\n"),
              "scene.toml:3: run.rate has type string (\"fast\"); expected a number > 0");
    // Floats where integers are expected are errors; integers where floats are, are not.
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = 0.02\n[particles.generator]\nn = 100.0\n"),
              "scene.toml:5: particles.generator.n has type float (100.0); expected an integer with "
              "2 <= n <= 10000000");
    EXPECT_EQ(error_of(base + "[physics]\nrepulsion = \"yes\"\n"),
              "scene.toml:7: physics.repulsion has type string (\"yes\"); expected true or false");
    EXPECT_EQ(error_of(base + "[numerics]\nthreads = 2.0\n"),
              "scene.toml:7: numerics.threads has type float (2.0); expected an integer with 0 <= threads <= 4096");
    EXPECT_EQ(error_of(base + "[output]\ndir = 3\n"),
              "scene.toml:7: output.dir has type integer (3); expected a string (the run folder)");
    EXPECT_EQ(error_of("run = 5\n"), "scene.toml:1: run has type integer (5); expected a table");
    EXPECT_EQ(error_of(base + "[physics]\nlubrication = 2\n"),
              "scene.toml:7: physics.lubrication has type integer (2); expected one of none, normal, tangential");
    EXPECT_EQ(error_of(base + "aspect = [5, \"x\", 1]\n"),
              "scene.toml:6: particles.generator.aspect has type array ([5, \"x\", 1]); expected an array of "
              "three numbers > 0 (Lx, Ly, Lz)");
}

TEST(SceneParser, IntegersAreAcceptedWhereFloatsAreExpected)
{
    const Scene s = io::parse_scene_text(base + "[physics]\ndrag = 2\n", "scene.toml");
    EXPECT_EQ(s.physics.drag, 2.0);
    const Scene t = io::parse_scene_text("[run]\nflow = \"shear\"\nrate = 1\nstrain = 10\n"
                                             "[particles.generator]\naspect = [4, 4, 2]\n",
                                             "scene.toml");
    EXPECT_EQ(t.rate, 1.0);
    EXPECT_EQ(t.strain, 10.0);
    EXPECT_EQ(t.particles.generator->aspect, (std::array<double, 3>{4, 4, 2}));
}

TEST(SceneParser, MissingRequiredKeyHasNoLine)
{
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\n[particles.generator]\n"),
              "scene.toml: missing required key run.rate (a number > 0)");
    EXPECT_EQ(error_of("[run]\nrate = 0.02\n"), "scene.toml: missing required key run.flow (one of shear, extension, mixed)");
    EXPECT_EQ(error_of(""), "scene.toml: missing required key run.flow (one of shear, extension, mixed)");
}

TEST(SceneParser, VolumeFractionOutsideZeroToPointSevenFourIsRefused)
{
    for (const char* phi : {"0.8", "0.74", "0", "-0.1"})
        EXPECT_EQ(error_of(base + "phi = " + phi + "\n"),
                  std::string("scene.toml:6: particles.generator.phi = ") + phi
                      + " is out of range; expected 0 < phi < 0.74");
    EXPECT_EQ(io::parse_scene_text(base + "phi = 0.73\n", "s").particles.generator->phi, 0.73);
}

TEST(SceneParser, SizeRatioBelowOneIsRefused)
{
    EXPECT_EQ(error_of(base + "size_ratio = 0.9\n"),
              "scene.toml:6: particles.generator.size_ratio = 0.9 is out of range; expected 1 <= size_ratio <= 10");
    EXPECT_EQ(error_of(base + "large_volume_fraction = 1.5\n"),
              "scene.toml:6: particles.generator.large_volume_fraction = 1.5 is out of range; expected "
              "0 <= large_volume_fraction <= 1");
}

TEST(SceneParser, FewerThanTwoParticlesAreRefused)
{
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = 0.02\n[particles.generator]\nn = 1\n"),
              "scene.toml:5: particles.generator.n = 1 is out of range; expected 2 <= n <= 10000000");
    EXPECT_EQ(error_of(base + "seed = -1\n"),
              "scene.toml:6: particles.generator.seed = -1 is out of range; expected seed >= 0");
}

TEST(SceneParser, NonPositiveRateIsRefused)
{
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = 0\n"),
              "scene.toml:3: run.rate = 0 is out of range; expected rate > 0");
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = -0.01\n"),
              "scene.toml:3: run.rate = -0.01 is out of range; expected rate > 0");
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = 1\nstrain = -1\n"),
              "scene.toml:4: run.strain = -1 is out of range; expected strain > 0");
}

TEST(SceneParser, NegativeStiffnessIsRefused)
{
    EXPECT_EQ(error_of(base + "[physics]\nkn = -100\n"),
              "scene.toml:7: physics.kn = -100 is out of range; expected kn > 0 or \"auto\"");
    EXPECT_EQ(error_of(base + "[physics]\nkt = -5.0\n"),
              "scene.toml:7: physics.kt = -5.0 is out of range; expected kt > 0");
    EXPECT_EQ(error_of(base + "[physics]\nkn = \"big\"\n"),
              "scene.toml:7: physics.kn = \"big\" is not allowed; expected \"auto\" or a number > 0");
    EXPECT_EQ(error_of(base + "[physics]\nkn = true\n"),
              "scene.toml:7: physics.kn has type boolean (true); expected \"auto\" or a number > 0");
    const Scene s = io::parse_scene_text(base + "[physics]\nkn = 2e4\n", "s");
    EXPECT_EQ(s.physics.kn, 2e4);
    EXPECT_FALSE(s.physics.kt.has_value());
    EXPECT_FALSE(io::parse_scene_text(base + "[physics]\nkn = \"auto\"\n", "s").physics.kn.has_value());
}

TEST(SceneParser, NegativeFrictionIsRefused)
{
    EXPECT_EQ(error_of(base + "[physics]\nmu = -1\n"),
              "scene.toml:7: physics.mu = -1 is out of range; expected mu >= 0");
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = 0.02\n[particles.generator]\n\n\n\n\n\n\n"
                       "[physics]\ndrag = 1\n\nmu_static = -0.5\n"),
              "scene.toml:14: physics.mu_static = -0.5 is out of range; expected mu_static >= 0");
}

TEST(SceneParser, DynamicFrictionAboveStaticIsRefused)
{
    EXPECT_EQ(error_of(base + "[physics]\nmu_static = 0.5\nmu_dynamic = 0.8\n"),
              "scene.toml:8: physics.mu_dynamic = 0.8 is out of range; expected mu_dynamic <= mu_static (0.5)");
    EXPECT_EQ(error_of(base + "[physics]\nmu_dynamic = 1.5\n"),
              "scene.toml:7: physics.mu_dynamic = 1.5 is out of range; expected mu_dynamic <= mu_static (1)");
    EXPECT_EQ(error_of(base + "[physics]\nmu = 1\nmu_static = 0.5\n"),
              "scene.toml:8: physics.mu_static = 0.5 may not be combined with physics.mu; expected either mu or "
              "mu_static and mu_dynamic");
    const Scene s = io::parse_scene_text(base + "[physics]\nmu_static = 0.7\nmu_dynamic = 0.5\n", "s");
    EXPECT_EQ(s.physics.mu_static, 0.7);
    EXPECT_EQ(s.physics.mu_dynamic, 0.5);
    const Scene t = io::parse_scene_text(base + "[physics]\nmu_static = 0.3\n", "s");
    EXPECT_EQ(t.physics.mu_dynamic, 0.3);  // mu_dynamic defaults to mu_static
}

TEST(SceneParser, EnumValueNotAllowedListsTheChoices)
{
    EXPECT_EQ(error_of("[run]\nflow = \"sheer\"\nrate = 0.02\n"),
              "scene.toml:2: run.flow = \"sheer\" is not allowed; expected one of shear, extension, mixed");
    EXPECT_EQ(error_of(base + "[physics]\nlubrication = \"full\"\n"),
              "scene.toml:7: physics.lubrication = \"full\" is not allowed; expected one of none, normal, tangential");
    EXPECT_EQ(error_of(base + "[numerics]\nintegrator = \"rk4\"\n"),
              "scene.toml:7: numerics.integrator = \"rk4\" is not allowed; expected one of predictor-corrector, euler");
    EXPECT_EQ(error_of(base + "[numerics]\nordering = \"nd\"\n"),
              "scene.toml:7: numerics.ordering = \"nd\" is not allowed; expected one of auto, amd, metis, cholmod");
    EXPECT_EQ(error_of(base + "[numerics]\nsolver = \"cg\"\n"),
              "scene.toml:7: numerics.solver = \"cg\" is not allowed; expected one of direct, pcg, block-jacobi, incomplete-cholesky, auto");
    EXPECT_EQ(error_of(base + "[physics]\nrepulsion_prefactor = \"half\"\n"),
              "scene.toml:7: physics.repulsion_prefactor = \"half\" is not allowed; expected one of derjaguin, unit");
}

TEST(SceneParser, SyntaxErrorNamesTheLine)
{
    const std::string msg = error_of(base + "\n[physics]\nmu = = 1\n");
    EXPECT_EQ(msg.rfind("scene.toml:8: TOML syntax error: ", 0), 0u) << msg;
    EXPECT_GT(msg.size(), std::string("scene.toml:8: TOML syntax error: ").size());
}

TEST(SceneParser, ConfigAndGeneratorAreExclusive)
{
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = 0.02\n[particles]\nconfig = \"c.txt\"\n[particles.generator]\n"),
              "scene.toml:6: particles.config and particles.generator are both given; expected exactly one of them");
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = 0.02\n"),
              "scene.toml: missing required key particles.config or particles.generator (exactly one of them)");
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = 0.02\n[particles]\nconfig = \"\"\n"),
              "scene.toml:5: particles.config = \"\" is not allowed; expected a non-empty string "
              "(a configuration file)");
}

TEST(SceneParser, NanAndInfinityAreOutOfRange)
{
    EXPECT_EQ(error_of(base + "[physics]\ndrag = nan\n"),
              "scene.toml:7: physics.drag = nan is out of range; expected drag > 0");
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = inf\n"),
              "scene.toml:3: run.rate = inf is out of range; expected rate > 0");
    EXPECT_EQ(error_of(base + "[physics]\ncontact_relaxation_time = -nan\n"),
              "scene.toml:7: physics.contact_relaxation_time = nan is out of range; expected a finite "
              "contact_relaxation_time");
    EXPECT_EQ(error_of(base + "aspect = [5, inf, 1]\n"),
              "scene.toml:6: particles.generator.aspect = [5, inf, 1] is out of range; expected three numbers > 0");
}

TEST(SceneParser, OtherRangesAndCrossChecks)
{
    EXPECT_EQ(error_of(base + "aspect = [5, 5]\n"),
              "scene.toml:6: particles.generator.aspect = [5, 5] is not allowed; expected an array of three "
              "numbers > 0 (Lx, Ly, Lz)");
    EXPECT_EQ(error_of(base + "aspect = [5, -5, 1]\n"),
              "scene.toml:6: particles.generator.aspect = [5, -5, 1] is out of range; expected three numbers > 0");
    EXPECT_EQ(error_of(base + "[numerics]\ndt_min = 0.1\ndt_max = 0.01\n"),
              "scene.toml:7: numerics.dt_min = 0.1 is out of range; expected dt_min <= dt_max (0.01)");
    EXPECT_EQ(error_of(base + "[numerics]\ndisp_max = 0.5\n"),
              "scene.toml:7: numerics.disp_max = 0.5 is out of range; expected 0 < disp_max <= 0.1");
    EXPECT_EQ(error_of(base + "[physics]\nlub_regularisation = 1\n"),
              "scene.toml:7: physics.lub_regularisation = 1 is out of range; expected 0 < lub_regularisation < 1");
    EXPECT_EQ(error_of(base + "[output]\ntransient = 1.0\n"),
              "scene.toml:7: output.transient = 1.0 is out of range; expected 0 <= transient < strain (1)");
    EXPECT_EQ(error_of(base + "[output]\ninterval = 0\n"),
              "scene.toml:7: output.interval = 0 is out of range; expected interval > 0");
    EXPECT_EQ(error_of(base + "[numerics]\nfixed_dt = 0\n"),
              "scene.toml:7: numerics.fixed_dt = 0 is out of range; expected fixed_dt > 0");
    EXPECT_EQ(error_of(base + "[numerics]\nsolver_tolerance = 0.1\n"),
              "scene.toml:7: numerics.solver_tolerance = 0.1 is out of range; expected 0 < solver_tolerance <= 0.001");
    EXPECT_EQ(error_of(base + "[numerics]\nrefactor_iterations = 0\n"),
              "scene.toml:7: numerics.refactor_iterations = 0 is out of range; expected 1 <= refactor_iterations <= 1000");
    EXPECT_EQ(error_of(base + "[numerics]\nswitch_iterations = 0\n"),
              "scene.toml:7: numerics.switch_iterations = 0 is out of range; expected 1 <= switch_iterations <= 5000");
    EXPECT_EQ(error_of(base + "[numerics]\nswitch_iterations = \"cost\"\n"),
              "scene.toml:7: numerics.switch_iterations = \"cost\" is not allowed; expected \"auto\" or an integer in [1, 5000]");
    EXPECT_EQ(error_of(base + "[output]\ngr_bin = 2\n"),
              "scene.toml:7: output.gr_bin = 2 is out of range; expected 0 < gr_bin <= 1");
    EXPECT_EQ(error_of(base + "[output]\ngr_range = 0.5\ngr_bin = 0.8\n"),
              "scene.toml:8: output.gr_bin = 0.8 is out of range; expected gr_bin <= gr_range (0.5)");
}

TEST(SceneParser, OverrideErrorsNameTheOverride)
{
    EXPECT_EQ(error_of(base, {"physics.mu=abc"}),
              "--set physics.mu=abc: physics.mu has type string (\"abc\"); expected a number >= 0");
    EXPECT_EQ(error_of(base, {"physics.mux=1"}).substr(0, 56),
              "--set physics.mux=1: unknown key physics.mux (allowed in");
    EXPECT_EQ(error_of(base, {"particles.generator.n=1"}),
              "--set particles.generator.n=1: particles.generator.n = 1 is out of range; expected 2 <= n <= 10000000");
    EXPECT_EQ(error_of(base, {"run.flow=sheer"}),
              "--set run.flow=sheer: run.flow = \"sheer\" is not allowed; expected one of shear, extension, mixed");
    EXPECT_EQ(error_of(base, {"physics.mu"}), "--set physics.mu: expected dotted.key=value (e.g. physics.mu=0.5)");
    EXPECT_EQ(error_of(base, {"=1"}), "--set =1: expected dotted.key=value (e.g. physics.mu=0.5)");
    EXPECT_EQ(error_of(base, {"a..b=1"}), "--set a..b=1: \"a..b\" is not a valid key; expected dotted.key=value");
    EXPECT_EQ(error_of(base, {"physcs.mu=1"}),
              "--set physcs.mu=1: unknown table [physcs] (allowed tables: run, particles, physics, numerics, output)");
    // An error in the file itself still names the file, even with overrides present.
    EXPECT_EQ(error_of(base + "[physics]\nmu = -1\n", {"physics.drag=2"}),
              "scene.toml:7: physics.mu = -1 is out of range; expected mu >= 0");
}

// ---------------------------------------------------------------- what a good scene gives

TEST(SceneParser, DefaultsAreThoseOfPhysicsSection14)
{
    const Scene s = io::parse_scene_text(base, "scene.toml");
    const Scene d;
    expect_same_scene(io::parse_scene_text(base, "scene.toml"),
                      [&] { Scene e = d; e.particles.generator = io::GeneratorSpec{}; e.particles.generator->n = 100; return e; }());
    EXPECT_EQ(s.source, "scene.toml");
    const auto& g = *s.particles.generator;
    EXPECT_EQ(g.aspect, (std::array<double, 3>{5, 5, 1}));
    EXPECT_EQ(g.size_ratio, 1.0);
    EXPECT_EQ(g.large_volume_fraction, 0.5);  // phi1 = phi2
    EXPECT_EQ(g.phi, 0.54);
    const auto& p = s.physics;
    EXPECT_EQ(p.mu_static, 1.0);
    EXPECT_EQ(p.mu_dynamic, 1.0);
    EXPECT_EQ(p.repulsion_length, 0.02);
    EXPECT_EQ(p.lub_regularisation, 1e-3);
    EXPECT_EQ(p.lub_max_gap, 0.5);
    EXPECT_EQ(p.drag, 1.0);
    EXPECT_EQ(p.contact_relaxation_time, 1e-3);
    EXPECT_FALSE(p.kt.has_value());  // kn / 2
    EXPECT_EQ(io::resolved_kt(s), 0.5 * io::resolved_kn(s));
    EXPECT_EQ(io::resolved_kn(s), 1e4);  // ~1e4 at the default rate
    EXPECT_EQ(s.numerics.disp_max, 1e-3);
    EXPECT_EQ(s.numerics.integrator, model::Integrator::predictor_corrector);
    EXPECT_EQ(s.output.interval, 0.01);
    EXPECT_EQ(p.repulsion_prefactor, model::RepulsionPrefactor::derjaguin);  // physics.md 15.1
}

TEST(SceneParser, EveryKeyIsRead)
{
    const Scene s = io::parse_scene_text(R"([run]
flow = "extension"
rate = 0.5
strain = 4
[particles.generator]
n = 321
phi = 0.5
size_ratio = 1.4
large_volume_fraction = 0.25
aspect = [4.0, 3, 2]
seed = 77
[physics]
lubrication = "normal"
lub_regularisation = 1e-2
lub_max_gap = 1.5
drag = 0.5
repulsion = false
repulsion_length = 0.05
repulsion_prefactor = "unit"
contacts = false
mu_static = 0.8
mu_dynamic = 0.6
kn = 3e4
kt = 1e4
contact_relaxation_time = -1
[numerics]
integrator = "euler"
disp_max = 2e-3
dt_min = 1e-6
dt_max = 1e-3
fixed_dt = 1e-4
skin = 0.3
threads = 2
ordering = "metis"
[output]
dir = "runs/x"
interval = 0.05
snapshot_interval = 0
transient = 2
overwrite = true
)",
                                             "scene.toml");
    EXPECT_EQ(s.flow, model::FlowType::extension);
    EXPECT_EQ(s.rate, 0.5);
    EXPECT_EQ(s.strain, 4.0);
    const auto& g = *s.particles.generator;
    EXPECT_EQ(g.n, 321);
    EXPECT_EQ(g.phi, 0.5);
    EXPECT_EQ(g.size_ratio, 1.4);
    EXPECT_EQ(g.large_volume_fraction, 0.25);
    EXPECT_EQ(g.aspect, (std::array<double, 3>{4, 3, 2}));
    EXPECT_EQ(g.seed, 77u);
    const auto& p = s.physics;
    EXPECT_EQ(p.lubrication, model::LubricationModel::normal);
    EXPECT_EQ(p.lub_regularisation, 1e-2);
    EXPECT_EQ(p.lub_max_gap, 1.5);
    EXPECT_EQ(p.drag, 0.5);
    EXPECT_FALSE(p.repulsion);
    EXPECT_EQ(p.repulsion_length, 0.05);
    EXPECT_EQ(p.repulsion_prefactor, model::RepulsionPrefactor::unit);
    EXPECT_FALSE(p.contacts);
    EXPECT_EQ(p.mu_static, 0.8);
    EXPECT_EQ(p.mu_dynamic, 0.6);
    EXPECT_EQ(p.kn, 3e4);
    EXPECT_EQ(p.kt, 1e4);
    EXPECT_EQ(p.contact_relaxation_time, -1.0);
    const auto& n = s.numerics;
    EXPECT_EQ(n.integrator, model::Integrator::euler);
    EXPECT_EQ(n.disp_max, 2e-3);
    EXPECT_EQ(n.dt_min, 1e-6);
    EXPECT_EQ(n.dt_max, 1e-3);
    EXPECT_EQ(n.fixed_dt, 1e-4);
    EXPECT_EQ(n.skin, 0.3);
    EXPECT_EQ(n.threads, 2);
    EXPECT_EQ(n.ordering, model::Ordering::metis);
    const auto& o = s.output;
    EXPECT_EQ(o.dir, "runs/x");
    EXPECT_EQ(o.interval, 0.05);
    EXPECT_EQ(o.snapshot_interval, 0.0);
    EXPECT_EQ(o.transient, 2.0);
    EXPECT_TRUE(o.overwrite);
    expect_round_trip(s);
}

TEST(SceneParser, OverridesAreAppliedBeforeValidation)
{
    const Scene s = io::parse_scene_text(base + "[physics]\nmu = 1\n",
                                             "scene.toml",
                                             {"physics.mu=0.5", "run.flow=extension", "particles.generator.n=150",
                                              "particles.generator.aspect=[4, 4, 2]", "numerics.threads=3",
                                              "output.dir=runs/sweep 1", "run.rate=0.1", "run.rate=0.2"});
    EXPECT_EQ(s.physics.mu_static, 0.5);
    EXPECT_EQ(s.physics.mu_dynamic, 0.5);
    EXPECT_EQ(s.flow, model::FlowType::extension);  // bare word read as a string
    EXPECT_EQ(s.particles.generator->n, 150);
    EXPECT_EQ(s.particles.generator->aspect, (std::array<double, 3>{4, 4, 2}));
    EXPECT_EQ(s.numerics.threads, 3);  // a table the file did not have
    EXPECT_EQ(s.output.dir, "runs/sweep 1");
    EXPECT_EQ(s.rate, 0.2);  // the later override wins

    // An override of mu_dynamic on a file giving mu keeps mu as the static coefficient.
    const Scene t = io::parse_scene_text(base + "[physics]\nmu = 0.8\n", "s", {"physics.mu_dynamic=0.3"});
    EXPECT_EQ(t.physics.mu_static, 0.8);
    EXPECT_EQ(t.physics.mu_dynamic, 0.3);
    const Scene u = io::parse_scene_text(base + "[physics]\nmu_static = 0.8\n", "s", {"physics.mu=0.2"});
    EXPECT_EQ(u.physics.mu_static, 0.2);
    EXPECT_EQ(u.physics.mu_dynamic, 0.2);
}

TEST(SceneParser, ConfigOverrideReplacesTheGeneratorAndViceVersa)
{
    const Scene s = io::parse_scene_text(base, "scene.toml", {"particles.config=conf.txt"});
    EXPECT_EQ(s.particles.config, "conf.txt");
    EXPECT_FALSE(s.particles.generator.has_value());

    const std::string with_config = "[run]\nflow = \"shear\"\nrate = 0.02\n[particles]\nconfig = \"c.txt\"\n";
    const Scene t = io::parse_scene_text(with_config, "scene.toml", {"particles.generator.n=64"});
    EXPECT_FALSE(t.particles.config.has_value());
    ASSERT_TRUE(t.particles.generator.has_value());
    EXPECT_EQ(t.particles.generator->n, 64);
    EXPECT_EQ(t.particles.generator->phi, 0.54);

    const Scene u = io::parse_scene_text(base, "s", {"particles.config=a.txt", "particles.generator.n=10"});
    EXPECT_FALSE(u.particles.config.has_value());
    EXPECT_EQ(u.particles.generator->n, 10);  // default for the rest: the old block went with config
}

TEST(SceneParser, RoundTripThroughSceneToToml)
{
    expect_round_trip(io::parse_scene_text(io::default_scene_text(), "default"));

    Scene s;
    s.particles.config = "data/conf \"odd\" \\ name.txt";
    s.rate = 1.0 / 3.0;
    s.strain = 0.1;
    s.physics.kt = 1234.5678901234567;
    s.physics.mu_static = 0.7;
    s.physics.mu_dynamic = 0.1 + 0.2;
    s.physics.contact_relaxation_time = 0.0;
    s.numerics.fixed_dt = 1e-7;
    s.output.transient = 0.05;
    s.output.dir = "runs/ä";
    expect_round_trip(s);

    Scene t;
    t.flow = model::FlowType::extension;
    t.particles.generator = io::GeneratorSpec{};
    t.particles.generator->aspect = {1.0 / 7, 2.5, 3};
    t.particles.generator->seed = 9'000'000'000'000'000'000u;
    t.physics.kn = 5e5;
    t.physics.lubrication = model::LubricationModel::none;
    t.numerics.ordering = model::Ordering::amd;
    t.numerics.switch_iterations = 120;   // a fixed count; the default 0 is written "auto"
    expect_round_trip(t);

    // kn unset is written as "auto"; optional unset keys are left out.
    const std::string text = io::scene_to_toml(t);
    EXPECT_NE(text.find("kn = 500000.0"), std::string::npos) << text;
    EXPECT_NE(io::scene_to_toml(s).find("kn = \"auto\""), std::string::npos);
    EXPECT_EQ(text.find("kt ="), std::string::npos);
    EXPECT_EQ(text.find("transient"), std::string::npos);
    EXPECT_EQ(text.find("fixed_dt"), std::string::npos);
}

// Numbers are written as the shortest text that reads back as the same double.
TEST(SceneParser, SceneToTomlWritesEachNumberShortest)
{
    Scene s = io::parse_scene_text(io::default_scene_text(), "default", {"particles.generator.phi=0.54"});
    s.physics.mu_static = s.physics.mu_dynamic = 0.1 + 0.2;
    std::string text = io::scene_to_toml(s);
    EXPECT_NE(text.find("\nphi = 0.54\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\nskin = 0.2\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\nmu_static = 0.30000000000000004\n"), std::string::npos) << "0.1 + 0.2 is not 0.3";
    expect_round_trip(s);
    for (std::size_t at; (at = text.find("0.30000000000000004")) != std::string::npos;) text.erase(at, 19);
    EXPECT_EQ(text.find("0000000000"), std::string::npos) << text;
}

TEST(SceneParser, StressControlAndSequencesRoundTripAndOverridesSwitchTheControl)
{
    Scene s;
    s.particles.generator = io::GeneratorSpec{};
    s.control = model::Control::stress;
    s.stress = 0.25;
    s.rate = model::stress_start_rate(0.25);
    expect_round_trip(s);
    EXPECT_EQ(io::scene_to_toml(s).find("\nrate ="), std::string::npos) << "a stress-controlled scene names no rate";

    Scene q;
    q.particles.generator = io::GeneratorSpec{};
    q.stages = {{model::Control::rate, 0.05, 0.5, {}}, {model::Control::stress, 0.1, 0.3, 0.1}};
    q.strain = 0.8;
    q.rate = 0.05;
    expect_round_trip(q);
    const Scene parsed = io::parse_scene_text(io::scene_to_toml(q), "q");
    EXPECT_EQ(parsed.strain, 0.8) << "a sequence lasts its stages' strains";

    // --stress on a rate-controlled scene, and --rate back on a stress-controlled one.
    const Scene o = io::parse_scene_text("[run]\nflow = \"shear\"\nrate = 0.02\n[particles.generator]\n", "o",
                                             {"run.control=\"stress\"", "run.stress=0.3"});
    EXPECT_EQ(o.control, model::Control::stress);
    EXPECT_EQ(o.stress, 0.3);
    EXPECT_EQ(o.rate, model::stress_start_rate(0.3));
    const Scene b = io::parse_scene_text("[run]\nflow = \"shear\"\ncontrol = \"stress\"\nstress = 0.3\n"
                                             "[particles.generator]\n", "b",
                                             {"run.rate=0.05"});
    EXPECT_EQ(b.control, model::Control::rate);
    EXPECT_EQ(b.rate, 0.05);
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\ncontrol = \"stress\"\nstress = 0.3\n[physics]\n"
                       "stiffness_table = \"t.txt\"\n[particles.generator]\n"),
              "scene.toml:6: physics.stiffness_table fixes kn, kt by the run's one rate; it needs run.control = "
              "\"rate\" and no [[run.stage]] (use kn = \"auto\" there)");
}

// ---------------------------------------------------------------- files

TEST(SceneParser, DefaultSceneFileMatchesTheEmbeddedText)
{
    const std::string path = source_dir + "/scenes/default.toml";
    EXPECT_EQ(read_text(path), io::default_scene_text());
    const Scene embedded = io::parse_scene_text(io::default_scene_text(), "<default>");
    expect_same_scene(io::parse_scene_file(path), embedded);
    EXPECT_EQ(embedded.flow, model::FlowType::shear);
    EXPECT_EQ(embedded.rate, 0.02);
    EXPECT_EQ(embedded.strain, 1.0);
    EXPECT_EQ(embedded.particles.generator->n, 200);
    EXPECT_EQ(embedded.particles.generator->phi, 0.54);
    EXPECT_EQ(embedded.particles.generator->aspect, (std::array<double, 3>{5, 5, 2}));
    EXPECT_EQ(embedded.particles.generator->seed, 1u);
    EXPECT_EQ(embedded.output.dir, "runs/default");
}

TEST(SceneParser, ExampleScenesParse)
{
    const Scene shear = io::parse_scene_file(source_dir + "/scenes/shear.toml");
    EXPECT_EQ(shear.flow, model::FlowType::shear);
    EXPECT_FALSE(shear.output.transient.has_value()) << "half the strain, as the default";
    const Scene ext = io::parse_scene_file(source_dir + "/scenes/extension.toml");
    EXPECT_EQ(ext.flow, model::FlowType::extension);
    EXPECT_EQ(ext.particles.generator->n, 2000);
}

TEST(SceneParser, FileErrorsNameTheFile)
{
    const std::string missing = source_dir + "/tests/data/scenes/no_such_scene.toml";
    try {
        io::parse_scene_file(missing);
        ADD_FAILURE() << "no error";
    } catch (const model::Error& e) {
        EXPECT_EQ(std::string(e.what()).rfind(missing + ": cannot read the scene file", 0), 0u) << e.what();
    }
    const std::string bad = source_dir + "/tests/data/scenes/bad_friction.toml";
    try {
        io::parse_scene_file(bad);
        ADD_FAILURE() << "no error";
    } catch (const model::Error& e) {
        EXPECT_EQ(std::string(e.what()), bad + ":9: physics.mu_static = -0.5 is out of range; expected mu_static >= 0");
    }
}

TEST(SceneParser, ConfigPathIsRelativeToTheSceneFile)
{
    const std::string dir = source_dir + "/tests/data/scenes";
    const Scene s = io::parse_scene_file(dir + "/with_config.toml");
    EXPECT_EQ(std::filesystem::path(*s.particles.config), std::filesystem::path(dir + "/conf.txt").lexically_normal());
    EXPECT_EQ(s.flow, model::FlowType::extension);
    // From text, from an absolute path, or from the command line: kept as given.
    EXPECT_EQ(io::parse_scene_text(read_text(dir + "/with_config.toml"), "x").particles.config, "conf.txt");
    EXPECT_EQ(io::parse_scene_file(dir + "/with_config.toml", {"particles.config=/abs/c.txt"}).particles.config,
              "/abs/c.txt");
    EXPECT_EQ(io::parse_scene_file(dir + "/with_config.toml", {"particles.config=here.txt"}).particles.config,
              "here.txt");
}

// ---------------------------------------------------------------- found by tests/fuzz/fuzz_scene

TEST(SceneParser, AnOverrideKeyThatIsOnlyACommentOrSpansLinesIsRefused)
{
    // "# note = 1" read as TOML has no key at all (it used to index an empty key list).
    EXPECT_EQ(error_of(base, {"# note=1"}), "--set # note=1: \"# note\" is not a valid key; expected dotted.key=value");
    EXPECT_EQ(error_of(base, {"[run]\nrate=1"}),
              "--set [run]\\nrate=1: \"[run]\\nrate\" is not a valid key; expected dotted.key=value");
}

TEST(SceneParser, NonAsciiOutsideStringsIsASyntaxErrorAndInsideThemIsText)
{
    // toml++ 3.3 reaches __builtin_unreachable on U+0424 where whitespace may be.
    EXPECT_EQ(error_of(base + "\xd0\xa4 = 1\n"),
              "scene.toml:6: TOML syntax error: byte 0xd0 outside a string or comment; expected ASCII there "
              "(non-ASCII text belongs in a quoted string)");
    EXPECT_NE(error_of(base + "[output]\ndir = 5.'\xd0\xa4'\n").find("scene.toml:7: TOML syntax error: byte 0xd0"),
              std::string::npos);
    EXPECT_NE(error_of(base, {"output.d\xd0\xa4r=1"}).find("is not a valid key"), std::string::npos);
    const auto scene = io::parse_scene_text(base + "# \xd0\xa4\n[output]\ndir = \"runs/\xd0\xa4\" # \xd0\xa4\n",
                                                "scene.toml", {"output.dir=\xd0\xa4"});
    EXPECT_EQ(scene.output.dir, "\xd0\xa4");
    EXPECT_EQ(io::parse_scene_text(base + "[output]\ndir = \"\"\"a\n\xd0\xa4\"\"\"\n", "scene.toml").output.dir,
              "a\n\xd0\xa4");
}

TEST(SceneParser, AnOverrideInsideAKeyThatIsNotATableNamesTheFileLine)
{
    // The apps add run.flow=...: "run = 5" used to be replaced silently by a table.
    EXPECT_EQ(error_of("run = 5\n[particles.generator]\nn = 100\n", {"run.flow=shear"}),
              "scene.toml:1: run has type integer (5); expected a table");
}

}  // namespace

// physics.stiffness_table: the row of the scene's rate gives kn and kt, the path is relative to the
// scene's folder, the resolved scene carries the values (and resumes without the file); combined
// with kn it is refused.
TEST(SceneParser, StiffnessTableGivesTheRowOfTheRate)
{
    const auto dir = std::filesystem::temp_directory_path() / ("suspflow_stiffness_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "k.txt") << "# rate kn kt\n0.02 3e4 1.5e4\n0.05 1e5 4e4  # a row comment\n";
    std::ofstream(dir / "s.toml") << "[run]\nflow = \"shear\"\nrate = 0.05\n[particles.generator]\nn = 100\n"
                                     "[physics]\nstiffness_table = \"k.txt\"\n";
    const Scene s = io::parse_scene_file((dir / "s.toml").string());
    EXPECT_EQ(s.physics.kn, 1e5);
    EXPECT_EQ(s.physics.kt, 4e4);
    EXPECT_EQ(s.physics.stiffness_table, (dir / "k.txt").lexically_normal().string());
    const Scene echo = io::parse_scene_text(io::scene_to_toml(s), "echo.toml");
    EXPECT_EQ(echo.physics.kn, 1e5);
    EXPECT_EQ(echo.physics.kt, 4e4);
    const Scene other = io::parse_scene_file((dir / "s.toml").string(), {"run.rate=0.02"});
    EXPECT_EQ(other.physics.kn, 3e4);
    try {
        io::parse_scene_file((dir / "s.toml").string(), {"physics.kn=1e5"});
        ADD_FAILURE() << "kn with a stiffness table was accepted";
    } catch (const model::Error& e) {
        EXPECT_NE(std::string(e.what()).find("physics.stiffness_table may not be combined with physics.kn"),
                  std::string::npos) << e.what();
    }
    std::filesystem::remove_all(dir);
}

TEST(SceneParser, ContactIntegratorAndSpringBoundTakeTheirNamesAndRange)
{
    EXPECT_EQ(io::parse_scene_text(base, "s").numerics.contact_integrator, model::ContactIntegrator::implicit_springs);
    EXPECT_FALSE(io::parse_scene_text(base, "s").numerics.spring_dt_bound.has_value());
    const Scene e = io::parse_scene_text(base + "[numerics]\ncontact_integrator = \"explicit\"\nspring_dt_bound = 0.5\n", "s");
    EXPECT_EQ(e.numerics.contact_integrator, model::ContactIntegrator::explicit_springs);
    EXPECT_EQ(e.numerics.spring_dt_bound, 0.5);
    expect_round_trip(e);
    EXPECT_EQ(error_of(base + "[numerics]\ncontact_integrator = \"semi\"\n"),
              "scene.toml:7: numerics.contact_integrator = \"semi\" is not allowed; expected one of implicit, explicit");
    EXPECT_NE(error_of(base + "[numerics]\nspring_dt_bound = \"tight\"\n").find("expected \"auto\" or a number in [0, 1000]"),
              std::string::npos);
    EXPECT_NE(error_of(base + "[numerics]\nspring_dt_bound = -1\n").find("scene.toml:7: numerics.spring_dt_bound"),
              std::string::npos);
}

// The contact laws (physics.md 5.5-5.7): Coulomb by default, the critical-load and bounded laws by name
// with their forces, and cohesion, each round-tripping through the writer within its range.
TEST(SceneParser, ContactLawKeysTakeTheirNamesAndRanges)
{
    const Scene d = io::parse_scene_text(base, "s");
    EXPECT_EQ(d.physics.friction, model::FrictionLaw::coulomb);
    EXPECT_EQ(d.physics.critical_load, 1.0);
    for (const auto& [name, law] : {std::pair{"critical-load", model::FrictionLaw::critical_load},
                                    std::pair{"critical-load-infinite-mu", model::FrictionLaw::critical_load_infinite_mu}}) {
        const Scene c = io::parse_scene_text(
            base + "[physics]\nrepulsion = false\nfriction = \"" + name + "\"\ncritical_load = 0.25\n", "s");
        EXPECT_EQ(c.physics.friction, law);
        EXPECT_EQ(c.physics.critical_load, 0.25);
        const Scene back = io::parse_scene_text(io::scene_to_toml(c), "echo.toml");
        EXPECT_EQ(back.physics.friction, law);
        EXPECT_EQ(back.physics.critical_load, 0.25);
    }
    EXPECT_EQ(error_of(base + "[physics]\ncritical_load = -1\n"),
              "scene.toml:7: physics.critical_load = -1 is out of range; expected critical_load > 0");
    EXPECT_EQ(error_of(base + "[physics]\nfriction = \"clm\"\n"),
              "scene.toml:7: physics.friction = \"clm\" is not allowed; expected one of coulomb, critical-load, "
              "critical-load-infinite-mu, bounded");
    const Scene b = io::parse_scene_text(base + "[physics]\nfriction = \"bounded\"\nmax_tangential_force = 3\n", "s");
    EXPECT_EQ(b.physics.friction, model::FrictionLaw::bounded);
    EXPECT_EQ(b.physics.max_tangential_force, 3.0);
    EXPECT_EQ(io::parse_scene_text(io::scene_to_toml(b), "echo.toml").physics.max_tangential_force, 3.0);
    EXPECT_EQ(error_of(base + "[physics]\nmax_tangential_force = 0\n"),
              "scene.toml:7: physics.max_tangential_force = 0 is out of range; expected max_tangential_force > 0");
    const Scene c = io::parse_scene_text(base + "[physics]\ncohesion = 2.5\n", "s");
    EXPECT_EQ(c.physics.cohesion, 2.5);
    EXPECT_EQ(io::parse_scene_text(io::scene_to_toml(c), "echo.toml").physics.cohesion, 2.5);
    EXPECT_EQ(error_of(base + "[physics]\ncohesion = -1\n"),
              "scene.toml:7: physics.cohesion = -1 is out of range; expected cohesion >= 0");
    EXPECT_NE(error_of("[run]\nflow = \"shear\"\ncontrol = \"stress\"\nstress = 0.1\n[particles.generator]\nn = 100\n[physics]\ncohesion = 1\n")
                  .find("physics.cohesion > 0 needs run.control = \"rate\""),
              std::string::npos);
}

// Brownian forces (physics.md 16): their keys round-trip; a Brownian scene takes explicit springs,
// and each setting the thermal force cannot run with is refused, naming its key.
TEST(SceneParser, BrownianScenesTakeExplicitSpringsAFixedStepAndRefuseWhatHasNoDrift)
{
    const std::string brownian = base + "[physics]\nbrownian = true\nbrownian_seed = 9\nrepulsion_strength = 50\n";
    const Scene b = io::parse_scene_text(brownian + "[numerics]\nfixed_dt = 1e-4\n", "s");
    EXPECT_TRUE(b.physics.brownian);
    EXPECT_EQ(b.physics.brownian_seed, 9u);
    EXPECT_EQ(b.physics.repulsion_strength, 50);
    EXPECT_EQ(b.numerics.contact_integrator, model::ContactIntegrator::explicit_springs);
    const Scene echo = io::parse_scene_text(io::scene_to_toml(b), "echo.toml");
    EXPECT_TRUE(echo.physics.brownian);
    EXPECT_EQ(echo.physics.brownian_seed, 9u);
    EXPECT_EQ(echo.physics.repulsion_strength, 50);
    EXPECT_NE(error_of(brownian).find("physics.brownian = true needs numerics.fixed_dt"), std::string::npos);
    EXPECT_NE(error_of(brownian + "[numerics]\nfixed_dt = 1e-4\nintegrator = \"euler\"\n")
                  .find("numerics.integrator = \"euler\" has no Brownian drift"),
              std::string::npos);
    EXPECT_NE(error_of(brownian + "[numerics]\nfixed_dt = 1e-4\ncontact_integrator = \"implicit\"\n")
                  .find("numerics.contact_integrator = \"implicit\" is not allowed with physics.brownian = true"),
              std::string::npos);
    EXPECT_NE(error_of("[run]\nflow = \"shear\"\ncontrol = \"stress\"\nstress = 0.1\n[particles.generator]\nn = 100\n"
                       "[physics]\nbrownian = true\n")
                  .find("physics.brownian = true needs run.control = \"rate\""),
              std::string::npos);
    EXPECT_NE(error_of(base + "[physics]\nrepulsion_strength = 5\n").find("needs physics.brownian = true"),
              std::string::npos);
}

// Rest (rate 0, physics.md 16) is a Brownian scene; without thermal forces nothing would move.
TEST(SceneParser, RateZeroIsRestAndNeedsBrownianForces)
{
    const std::string rest = "[run]\nflow = \"shear\"\nrate = 0\n[particles.generator]\nn = 100\n"
                             "[physics]\nbrownian = true\n[numerics]\nfixed_dt = 1e-3\n";
    const Scene s = io::parse_scene_text(rest, "s");
    EXPECT_EQ(s.rate, 0.0);
    EXPECT_EQ(io::parse_scene_text(io::scene_to_toml(s), "echo.toml").rate, 0.0);
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = -1\n[physics]\nbrownian = true\n"),
              "scene.toml:3: run.rate = -1 is out of range; expected rate >= 0");
    EXPECT_EQ(error_of("[run]\nflow = \"shear\"\nrate = 0\n[physics]\nbrownian = false\n"),
              "scene.toml:3: run.rate = 0 is out of range; expected rate > 0");
}

// The stiffness feedback (physics.md 8.6): its defaults, names, ranges, and a window that holds
// at least one output state.
TEST(SceneParser, StiffnessFeedbackKeysTakeTheirNamesAndRanges)
{
    const Scene d = io::parse_scene_text(base, "s");
    EXPECT_EQ(d.physics.auto_stiffness, model::AutoStiffness::feedback);
    EXPECT_TRUE(io::kn_feedback(d));
    EXPECT_TRUE(io::kt_feedback(d));
    const Scene r = io::parse_scene_text(base + "[physics]\nauto_stiffness = \"rate\"\noverlap_target = 0.01\n"
                                                    "stretch_target = 0.02\nstiffness_window = 0.5\n", "s");
    EXPECT_EQ(r.physics.auto_stiffness, model::AutoStiffness::rate);
    EXPECT_FALSE(io::kn_feedback(r));
    EXPECT_EQ(r.physics.overlap_target, 0.01);
    EXPECT_EQ(r.physics.stretch_target, 0.02);
    EXPECT_EQ(r.physics.stiffness_window, 0.5);
    expect_round_trip(r);
    EXPECT_FALSE(io::kt_feedback(io::parse_scene_text(base + "[physics]\nkt = 1e4\n", "s")));
    EXPECT_FALSE(io::kn_feedback(io::parse_scene_text(base + "[physics]\nkn = 1e4\n", "s")));
    EXPECT_EQ(error_of(base + "[physics]\nauto_stiffness = \"rule\"\n"),
              "scene.toml:7: physics.auto_stiffness = \"rule\" is not allowed; expected one of feedback, rate");
    EXPECT_EQ(error_of(base + "[physics]\noverlap_target = 0\n"),
              "scene.toml:7: physics.overlap_target = 0 is out of range; expected 0 < overlap_target <= 0.1");
    EXPECT_EQ(error_of(base + "[physics]\noverlap_target = 0.2\n"),
              "scene.toml:7: physics.overlap_target = 0.2 is out of range; expected 0 < overlap_target <= 0.1");
    EXPECT_EQ(error_of(base + "[physics]\nstretch_target = -1e-3\n"),
              "scene.toml:7: physics.stretch_target = -0.001 is out of range; expected 0 < stretch_target <= 1");
    EXPECT_EQ(error_of(base + "[physics]\nstiffness_window = 0\n"),
              "scene.toml:7: physics.stiffness_window = 0 is out of range; expected stiffness_window > 0");
    EXPECT_EQ(error_of(base + "[physics]\nstiffness_window = 0.005\n"),
              "scene.toml:7: physics.stiffness_window = 0.005 is out of range; expected stiffness_window >= "
              "output.interval (0.01)");
    EXPECT_EQ(io::parse_scene_text(base + "[output]\ninterval = 0.2\n", "s").physics.stiffness_window, 0.2)
        << "the default window grows to the output interval";
    EXPECT_NO_THROW(io::parse_scene_text(base + "[physics]\nkn = 1e5\nstiffness_window = 0.005\n", "s"))
        << "a fixed kn has no window to check";
}

// scenes/shear.toml says it writes every key at its default: resolved, it is the scene of the
// two required keys alone (every line of scene_to_toml but the comments).
TEST(SceneParser, TheTemplateSceneHoldsTheRealDefaults)
{
    auto without_comments = [](const std::string& text) {
        std::istringstream in(text);
        std::string line, out;
        while (std::getline(in, line))
            if (line.rfind('#', 0) != 0) out += line + "\n";
        return out;
    };
    const Scene shear = io::parse_scene_file(source_dir + "/scenes/shear.toml");
    const Scene bare = io::parse_scene_text("[run]\nflow = \"shear\"\nrate = 0.02\n[particles.generator]\n", "bare");
    EXPECT_EQ(without_comments(io::scene_to_toml(shear)), without_comments(io::scene_to_toml(bare)));
}

TEST(SceneParser, RollingAndTwistingResistanceTakeACoefficientAndAStiffnessThatFollowsKtUnlessFixed)
{
    const Scene d = io::parse_scene_text(base, "s");
    EXPECT_EQ(d.physics.mu_rolling, 0.0);
    EXPECT_EQ(d.physics.mu_twisting, 0.0);
    EXPECT_FALSE(d.physics.kr.has_value()) << "kr = \"kt\" by default";
    EXPECT_FALSE(d.physics.kw.has_value());
    const Scene r = io::parse_scene_text(base + "[physics]\nmu_rolling = 0.1\nkr = 2000\nmu_twisting = 0.05\nkw = \"kt\"\n", "s");
    EXPECT_EQ(r.physics.mu_rolling, 0.1);
    EXPECT_EQ(r.physics.kr, 2000.0);
    EXPECT_EQ(r.physics.mu_twisting, 0.05);
    EXPECT_FALSE(r.physics.kw.has_value());
    const Scene back = io::parse_scene_text(io::scene_to_toml(r), "echo.toml");
    EXPECT_EQ(back.physics.mu_rolling, 0.1);
    EXPECT_EQ(back.physics.kr, 2000.0);
    EXPECT_EQ(back.physics.mu_twisting, 0.05);
    EXPECT_FALSE(back.physics.kw.has_value());
    EXPECT_EQ(error_of(base + "[physics]\nmu_rolling = -0.1\n"),
              "scene.toml:7: physics.mu_rolling = -0.1 is out of range; expected mu_rolling >= 0");
    EXPECT_EQ(error_of(base + "[physics]\nkr = 0\n"), "scene.toml:7: physics.kr = 0 is out of range; expected kr > 0");
    EXPECT_EQ(error_of(base + "[physics]\nkw = \"kn\"\n"),
              "scene.toml:7: physics.kw = \"kn\" is not allowed; expected \"kt\" or a number > 0");
}
