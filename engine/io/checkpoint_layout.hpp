// checkpoint_layout.hpp: the one description of a checkpoint's payload, field by field in the
// order it is stored.  Each section is a template over an archive: a Saver walks it to write a
// World and LoopState, a Loader walks the same lines to read them back (with the checks on what
// it read and the values older format versions lack), and the configuration view of a checkpoint
// walks its first sections.  A field added here is written, read and checked at once.
#pragma once

#include "engine/io/binary_stream.hpp"
#include "engine/io/run_output.hpp"
#include "engine/model/cell_geometry.hpp"
#include "engine/model/units.hpp"
#include "components/world.hpp"

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace io::checkpoint_layout {

inline constexpr std::uint64_t max_entries = 1ull << 34;   // sanity bound on any stored array

// Writes each field in the machine's native layout.
class Saver {
public:
    static constexpr bool loading = false;
    Saver(BinaryWriter& w, std::uint32_t version) : w_(w), version_(version) {}
    bool since(std::uint32_t) const { return true; }   // a build writes its own, newest version
    std::uint32_t version() const { return version_; }
    void section(const char (&tag)[5]) { w_.tag(tag); }
    template <class T>
    void value(const T& x)
    {
        w_.put(x);
    }
    template <class Stored, class T>
    void value_as(const T& x)
    {
        w_.put(static_cast<Stored>(x));
    }
    void flag(bool b) { w_.put<std::uint8_t>(b ? 1 : 0); }
    void text(const std::string& s) { w_.put(s); }
    template <class T>
    void array(const std::vector<T>& v, std::uint64_t /*max_size*/)
    {
        w_.put(v);
    }
    template <class Derived>
    void matrix(const Eigen::PlainObjectBase<Derived>& m, std::int64_t /*rows*/, std::int64_t /*cols*/)
    {
        w_.put_matrix(m);
    }
    template <class Why>
    void require(bool, Why&&) const
    {
    }

private:
    BinaryWriter& w_;
    std::uint32_t version_;
};

// Reads each field back, bounds-checked; `require` turns a value out of range into a damage error.
class Loader {
public:
    static constexpr bool loading = true;
    Loader(BinaryReader& r, std::uint32_t version) : r_(r), version_(version) {}
    bool since(std::uint32_t v) const { return version_ >= v; }
    std::uint32_t version() const { return version_; }
    void section(const char (&tag)[5]) { r_.expect_tag(tag); }
    template <class T>
    void value(T& x)
    {
        x = r_.get<T>();
    }
    template <class Stored, class T>
    void value_as(T& x)
    {
        x = static_cast<T>(r_.get<Stored>());
    }
    void flag(bool& b) { b = r_.get<std::uint8_t>() != 0; }
    void text(std::string& s) { s = r_.get_string(); }
    template <class T>
    void array(std::vector<T>& v, std::uint64_t max_size)
    {
        r_.get(v, max_size);
    }
    template <class Derived>
    void matrix(Eigen::PlainObjectBase<Derived>& m, std::int64_t rows, std::int64_t cols)   // < 0: any size
    {
        r_.get_matrix(m, rows, cols);
    }
    template <class Why>
    void require(bool ok, Why&& why) const
    {
        if (!ok) r_.fail(why());
    }

private:
    BinaryReader& r_;
    std::uint32_t version_;
};

// What a file of an older version lacks comes from the scene: its fixed stiffnesses and one rate.
struct SceneFallbacks {
    components::ContactStiffness fixed;
    double rate = 0;
};

// Counts of the header; every array of particles or pairs is checked against them.
struct Counts {
    std::uint64_t particles = 0, pairs = 0;
};

template <class Ar, class C>
void cell_fields(Ar& ar, C& c)
{
    ar.template value_as<std::uint8_t>(c.kind);
    ar.require(static_cast<unsigned>(c.kind) <= 2, [&] { return "cell kind " + std::to_string(static_cast<unsigned>(c.kind)); });
    ar.value(c.lx);
    ar.value(c.ly);
    ar.value(c.lz);
    ar.matrix(c.basis, 3, 3);
    ar.matrix(c.basis_inverse, 3, 3);
    ar.value(c.shift);
    ar.value(c.eps_since_remap);
    ar.value(c.remaps);
    if (c.kind == components::CellKind::mixed) {   // a kind no older build writes
        ar.value(c.beta3);
        ar.require(c.beta3 >= 0 && c.beta3 < 1, [&] { return "mixed cell with beta3 = " + std::to_string(c.beta3); });
        if constexpr (Ar::loading) model::refresh_derived(c);
    }
}

template <class Ar, class R>
void response_fields(Ar& ar, R& f)
{
    for (auto* x : {&f.kappa, &f.lambda0, &f.lambda3, &f.pressure, &f.angle, &f.sigma_d1d3, &f.sigma_d2d3}) ar.value(*x);
}

// Version 5 added the stretch and the stiffnesses in use (before: the scene's fixed kn, kt),
// version 6 the rate and eps_dot kappa (before: the scene's one rate).
template <class Ar, class S>
void sample_fields(Ar& ar, S& s, const SceneFallbacks& scene)
{
    ar.value(s.strain);
    for (auto* f : {&s.total, &s.hydro, &s.contact, &s.repulsive}) response_fields(ar, *f);
    for (auto* x : {&s.viscosity, &s.n1, &s.n2, &s.contacts_per_particle, &s.sliding_fraction, &s.max_overlap, &s.dt,
                    &s.residual, &s.order})
        ar.value(*x);
    ar.matrix(s.sigma_repulsive_units, 3, 3);
    ar.template value_as<std::int32_t>(s.solver_iterations);
    if (ar.since(5)) {
        for (auto* x : {&s.max_stretch, &s.kn, &s.kt}) ar.value(*x);
    } else if constexpr (Ar::loading) {
        s.kn = scene.fixed.kn;
        s.kt = scene.fixed.kt;
    }
    if (ar.since(6)) {
        ar.value(s.rate);
        ar.value(s.stress);
    } else if constexpr (Ar::loading) {
        s.rate = scene.rate;
        s.stress = model::dissipative_stress(s.total.kappa, scene.rate);
    }
}

template <class Ar, class W>
void clock_section(Ar& ar, W& world)
{
    ar.section("CLOK");
    ar.value(world.clock.time);
    ar.value(world.clock.dt);
    ar.value(world.clock.step);
}

template <class Ar, class W>
void cell_section(Ar& ar, W& world)
{
    ar.section("CELL");
    cell_fields(ar, world.cell);
}

template <class Ar, class W>
void particle_section(Ar& ar, W& world, const Counts& counts)
{
    const auto n = static_cast<std::int64_t>(counts.particles);
    auto& p = world.particles;
    ar.section("PART");
    ar.matrix(p.position, 3, n);
    ar.matrix(p.radius, n, 1);
    ar.array(p.species, counts.particles);
    ar.matrix(p.velocity_na, 3, n);
    ar.matrix(p.omega_na, 3, n);
    // The repulsion amplitude F_R(0)/F_H = 1 / rate, which nothing reads back: the rate is in
    // CTRL (before version 6: the scene's, as set up).
    double amplitude = 1.0 / world.control.rate;
    ar.value(amplitude);
    ar.require(p.species.size() == counts.particles, [&] { return "species of " + std::to_string(p.species.size()) + " particles"; });
}

template <class Ar, class W>
void pair_section(Ar& ar, W& world, const Counts& counts)
{
    const std::uint64_t n = counts.particles, n_pairs = counts.pairs;
    auto& q = world.pairs;
    ar.section("PAIR");
    ar.array(q.i, n_pairs);
    ar.array(q.j, n_pairs);
    for (auto* m : {&q.r, &q.shift, &q.normal, &q.xi}) ar.matrix(*m, 3, static_cast<std::int64_t>(n_pairs));
    ar.array(q.distance, n_pairs);
    ar.array(q.gap, n_pairs);
    ar.array(q.tracked, n_pairs);
    ar.array(q.contact, n_pairs);
    ar.array(q.sliding, n_pairs);
    ar.value(q.max_slip_speed);
    for (std::size_t size : {q.i.size(), q.j.size(), q.distance.size(), q.gap.size(), q.tracked.size(), q.contact.size(),
                             q.sliding.size()})
        ar.require(size == n_pairs, [&] { return "a pair array of " + std::to_string(size) + " entries"; });
    // The per-pair checks loop over every pair: only a loader runs them (a checkpoint is written
    // at every output time).
    if constexpr (Ar::loading)
        for (std::size_t k = 0; k < q.i.size() && k < q.j.size(); ++k)
            ar.require(q.i[k] >= 0 && q.j[k] > q.i[k] && static_cast<std::uint64_t>(q.j[k]) < n, [&] {
                return "pair " + std::to_string(k) + " joins particles " + std::to_string(q.i[k]) + " and " +
                       std::to_string(q.j[k]);
            });
    auto& pp = world.particle_pairs;
    ar.array(pp.start, n + 1);
    ar.array(pp.pair, 2 * n_pairs);
    ar.array(pp.second, 2 * n_pairs);
    ar.require(pp.start.size() == n + 1 && pp.start.front() == 0 &&
                   static_cast<std::size_t>(pp.start.back()) == pp.pair.size() && pp.pair.size() == pp.second.size(),
               [] { return std::string("the per-particle pair index is inconsistent"); });
    if constexpr (Ar::loading)
        for (std::int32_t k : pp.pair)
            ar.require(k >= 0 && static_cast<std::uint64_t>(k) < n_pairs,
                       [&] { return "per-particle index to pair " + std::to_string(k); });
}

template <class Ar, class W>
void neighbour_section(Ar& ar, W& world, const Counts& counts)
{
    auto& nb = world.neighbours;
    ar.section("NBRS");
    ar.matrix(nb.position_at_build, 3, static_cast<std::int64_t>(counts.particles));
    ar.value(nb.list_cutoff);
    ar.value(nb.rebuilds);
    ar.flag(nb.rebuilt_this_step);
    cell_fields(ar, nb.cell_at_build);
}

template <class Ar, class W>
void integrator_section(Ar& ar, W& world)
{
    auto& in = world.integrator;
    ar.section("INTG");
    for (auto* m : {&in.position_start, &in.velocity_pred, &in.omega_pred, &in.pair_r_start, &in.pair_shift_start,
                    &in.pair_normal_start, &in.xi_start})
        ar.matrix(*m, 3, -1);
    ar.array(in.contact_start, max_entries);
    ar.array(in.sliding_start, max_entries);
    ar.array(in.tracked_start, max_entries);
    ar.value(in.dt_pending);
    ar.value(in.next_stop);
    ar.flag(in.landed_on_stop);
}

// Version 2 added the per-stage warm starts (before: empty, so the first solves start from the
// last total velocity), version 3 the cost model's inputs (before: the next pattern is analysed
// for them), version 4 the automatic solver's latest limit (before: 0 until the next solve),
// version 7 the pattern of the latest analysis (before: none, so analysing the current pattern
// again after loading counts as a new analysis), version 8 the matrix of the incomplete-Cholesky
// preconditioner, its pattern and age (before: none, so the next solve computes one).
template <class Ar, class W>
void linear_section(Ar& ar, W& world)
{
    auto& l = world.linear;
    ar.section("LINR");
    ar.template value_as<std::int32_t>(l.dofs_per_particle);
    ar.require(l.dofs_per_particle == 3 || l.dofs_per_particle == 6,
               [&] { return std::to_string(l.dofs_per_particle) + " degrees of freedom per particle"; });
    ar.value(l.pattern_version);
    ar.matrix(l.solution, -1, -1);
    ar.array(l.factored_values, max_entries);
    ar.value(l.factored_version);
    ar.matrix(l.warm_split, -1, -1);
    ar.matrix(l.warm_total, -1, 1);
    for (auto& warm : l.warm_stage) {
        if (ar.since(2))
            ar.matrix(warm, -1, 1);
        else if constexpr (Ar::loading)
            warm.resize(0);
    }
    ar.flag(l.refactor_next);
    for (auto* c : {&l.analyses, &l.factorisations, &l.solves, &l.pcg_solves, &l.pcg_iterations, &l.pcg_fallbacks})
        ar.value(*c);
    ar.template value_as<std::int32_t>(l.last_iterations);
    for (auto* s : {&l.last_residual, &l.seconds_assemble, &l.seconds_analyse, &l.seconds_factorise, &l.seconds_solve,
                    &l.seconds_pcg})
        ar.value(*s);
    if (ar.since(3)) {
        ar.value(l.factor_flops);
        ar.value(l.factor_entries);
    } else if constexpr (Ar::loading) {
        l.factor_flops = l.factor_entries = 0;
    }
    if (ar.since(4))
        ar.template value_as<std::int32_t>(l.switch_limit);
    else if constexpr (Ar::loading)
        l.switch_limit = 0;
    if (ar.since(7))
        ar.value(l.analysed_version);
    else if constexpr (Ar::loading)
        l.analysed_version = ~std::uint64_t{0};
    if (ar.since(8)) {
        ar.array(l.preconditioner_values, max_entries);
        ar.value(l.preconditioner_version);
        ar.template value_as<std::int32_t>(l.preconditioner_age);
    } else if constexpr (Ar::loading) {
        l.preconditioner_values.clear();
        l.preconditioner_version = 0;
        l.preconditioner_age = 0;
    }
}

// Version 5 added the stretch and the stiffness feedback (before: the scene's fixed kn, kt,
// which World::stiffness holds already).
template <class Ar, class W>
void stress_section(Ar& ar, W& world)
{
    auto& st = world.stress;
    ar.section("STRS");
    for (auto* m : {&st.hydrodynamic, &st.contact, &st.repulsive}) ar.matrix(*m, 3, 3);
    ar.flag(st.valid);
    ar.template value_as<std::int32_t>(st.contacts);
    ar.template value_as<std::int32_t>(st.sliding);
    ar.value(st.max_overlap);
    if (!ar.since(5)) return;
    ar.value(st.max_stretch);
    auto& k = world.stiffness;
    ar.section("STIF");
    for (auto* x : {&k.kn, &k.kt, &k.window_start, &k.largest_overlap, &k.largest_stretch}) ar.value(*x);
    ar.value(k.adjustments);
}

// Version 6 added the rate as a number of its own and what holds it (before: the scene's one rate).
template <class Ar, class W>
void control_section(Ar& ar, W& world)
{
    if (!ar.since(6)) {
        if constexpr (Ar::loading) world.stress.rate = world.control.rate;
        return;
    }
    auto& c = world.control;
    ar.section("CTRL");
    ar.value(c.rate);
    ar.value(c.stress_target);
    ar.value(c.floored);
    ar.value(world.stress.rate);
    for (auto& warm : world.linear.warm_stage_rate_free) ar.matrix(warm, -1, -1);
    ar.require(c.rate > 0 && c.stress_target >= 0, [&] { return "rate " + std::to_string(c.rate); });
}

template <class Ar, class W>
void microstructure_section(Ar& ar, W& world)
{
    auto& m = world.microstructure;
    ar.section("MICR");
    const std::size_t cells = static_cast<std::size_t>(m.bins_per_axis()) * static_cast<std::size_t>(m.bins_per_axis());
    ar.array(m.lab, cells);
    ar.array(m.principal, cells);
    ar.array(m.angles, static_cast<std::uint64_t>(m.angle_bins));
    ar.require((m.lab.empty() || m.lab.size() == cells) && m.lab.size() == m.principal.size() &&
                   (m.angles.empty() || m.angles.size() == static_cast<std::size_t>(m.angle_bins)),
               [] { return std::string("histograms of another size than the scene's g(r) bins"); });
    ar.value(m.frames);
    ar.value(m.density_sum);
    ar.value(m.particles_sum);
    ar.value(m.order);
}

// Version 9 added the rolling and twisting springs (before: none, the only contacts that build had).
template <class Ar, class W>
void rolling_section(Ar& ar, W& world, const Counts& counts)
{
    if (!ar.since(9)) return;
    auto& r = world.rolling;
    ar.section("ROLL");
    bool stored = r.enabled;
    ar.flag(stored);
    ar.require(stored == r.enabled, [&] {
        return std::string(stored ? "rolling springs for a scene without rolling resistance"
                                  : "no rolling springs for a scene with rolling resistance");
    });
    if (!stored) return;
    const std::uint64_t n_pairs = counts.pairs;
    ar.matrix(r.roll, 3, static_cast<std::int64_t>(n_pairs));
    ar.array(r.twist, n_pairs);
    ar.array(r.rolling_at_limit, n_pairs);
    ar.array(r.twisting_at_limit, n_pairs);
    ar.array(r.key, n_pairs);
    ar.value(r.list_rebuilds);
    for (std::size_t size : {r.twist.size(), r.rolling_at_limit.size(), r.twisting_at_limit.size(), r.key.size()})
        ar.require(size == n_pairs, [&] { return "a rolling spring array of " + std::to_string(size) + " entries"; });
}

// The sections the configuration view of a checkpoint reads: the box and the particles.
template <class Ar, class W>
void configuration_sections(Ar& ar, W& world, const Counts& counts)
{
    clock_section(ar, world);
    cell_section(ar, world);
    particle_section(ar, world, counts);
}

template <class Ar, class W>
void world_sections(Ar& ar, W& world, const Counts& counts)
{
    configuration_sections(ar, world, counts);
    pair_section(ar, world, counts);
    neighbour_section(ar, world, counts);
    integrator_section(ar, world);
    linear_section(ar, world);
    stress_section(ar, world);
    control_section(ar, world);
    microstructure_section(ar, world);
    rolling_section(ar, world, counts);
}

// The run loop's state between two steps; the samples are the averaging accumulators.
template <class Ar, class L>
void loop_section(Ar& ar, L& s, const SceneFallbacks& scene)
{
    ar.section("LOOP");
    ar.template value_as<std::int64_t>(s.output_index);
    ar.value(s.next_snapshot);
    ar.value(s.next_checkpoint);
    ar.value(s.dt_since_output);
    ar.template value_as<std::int64_t>(s.steps_since_output);
    ar.flag(s.pending_sample);
    ar.value(s.wall_seconds);
    ar.value(s.series_bytes);
    ar.value(s.snapshot_bytes);
    std::uint64_t count = s.samples.size();
    ar.value(count);
    ar.require(count <= max_entries, [&] { return std::to_string(count) + " samples"; });
    if constexpr (Ar::loading) s.samples.assign(count, Sample{});
    for (auto& sample : s.samples) sample_fields(ar, sample, scene);
}

}  // namespace io::checkpoint_layout
