#include "io/checkpoint.hpp"

#include "io/binary_stream.hpp"
#include "model/cell_geometry.hpp"
#include "io/file_io.hpp"
#include "io/run_configuration.hpp"
#include "io/scene_parser.hpp"
#include "model/units.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace io {

namespace fs = std::filesystem;

namespace {

constexpr char magic[8] = {'S', 'U', 'S', 'P', 'C', 'K', 'P', 'T'};
constexpr std::size_t header_size = 48;
constexpr std::uint64_t max_entries = 1ull << 34;   // sanity bound on any stored array

void put_cell(BinaryWriter& w, const components::Cell& c)
{
    w.put<std::uint8_t>(static_cast<std::uint8_t>(c.kind));
    w.put(c.lx);
    w.put(c.ly);
    w.put(c.lz);
    w.put_matrix(c.basis);
    w.put_matrix(c.basis_inverse);
    w.put(c.shift);
    w.put(c.eps_since_remap);
    w.put(c.remaps);
    if (c.kind == components::CellKind::mixed) w.put(c.beta3);   // a kind no older build writes
}

void get_cell(BinaryReader& r, components::Cell& c)
{
    const auto kind = r.get<std::uint8_t>();
    if (kind > 2) r.fail("cell kind " + std::to_string(kind));
    c.kind = static_cast<components::CellKind>(kind);
    c.lx = r.get<double>();
    c.ly = r.get<double>();
    c.lz = r.get<double>();
    r.get_matrix(c.basis, 3, 3);
    r.get_matrix(c.basis_inverse, 3, 3);
    c.shift = r.get<double>();
    c.eps_since_remap = r.get<double>();
    c.remaps = r.get<std::int64_t>();
    if (c.kind == components::CellKind::mixed) {
        c.beta3 = r.get<double>();
        if (!(c.beta3 >= 0 && c.beta3 < 1)) r.fail("mixed cell with beta3 = " + std::to_string(c.beta3));
        model::refresh_derived(c);
    }
}

void put_response(BinaryWriter& w, const components::ResponseFunctions& f)
{
    for (double x : {f.kappa, f.lambda0, f.lambda3, f.pressure, f.angle, f.sigma_d1d3, f.sigma_d2d3}) w.put(x);
}

void get_response(BinaryReader& r, components::ResponseFunctions& f)
{
    for (double* x : {&f.kappa, &f.lambda0, &f.lambda3, &f.pressure, &f.angle, &f.sigma_d1d3, &f.sigma_d2d3})
        *x = r.get<double>();
}

void put_sample(BinaryWriter& w, const Sample& s)
{
    w.put(s.strain);
    for (const auto* f : {&s.total, &s.hydro, &s.contact, &s.repulsive}) put_response(w, *f);
    for (double x : {s.viscosity, s.n1, s.n2, s.contacts_per_particle, s.sliding_fraction, s.max_overlap, s.dt,
                     s.residual, s.order})
        w.put(x);
    w.put_matrix(s.sigma_repulsive_units);
    w.put<std::int32_t>(s.solver_iterations);
    for (double x : {s.max_stretch, s.kn, s.kt, s.rate, s.stress}) w.put(x);
}

// Version 5 added the stretch and the stiffnesses in use (before: the scene's fixed kn, kt),
// version 6 the rate and eps_dot kappa (before: the scene's one rate).
void get_sample(BinaryReader& r, Sample& s, std::uint32_t version, const components::ContactStiffness& fixed,
                double rate)
{
    s.strain = r.get<double>();
    for (auto* f : {&s.total, &s.hydro, &s.contact, &s.repulsive}) get_response(r, *f);
    for (double* x : {&s.viscosity, &s.n1, &s.n2, &s.contacts_per_particle, &s.sliding_fraction, &s.max_overlap,
                      &s.dt, &s.residual, &s.order})
        *x = r.get<double>();
    r.get_matrix(s.sigma_repulsive_units, 3, 3);
    s.solver_iterations = r.get<std::int32_t>();
    if (version >= 5) {
        for (double* x : {&s.max_stretch, &s.kn, &s.kt}) *x = r.get<double>();
    } else {
        s.kn = fixed.kn;
        s.kt = fixed.kt;
    }
    if (version >= 6) {
        s.rate = r.get<double>();
        s.stress = r.get<double>();
    } else {
        s.rate = rate;
        s.stress = model::dissipative_stress(s.total.kappa, rate);
    }
}

void put_world(BinaryWriter& w, const components::World& world)
{
    w.tag("CLOK");
    w.put(world.clock.time);
    w.put(world.clock.dt);
    w.put(world.clock.step);

    w.tag("CELL");
    put_cell(w, world.cell);

    const auto& p = world.particles;
    w.tag("PART");
    w.put_matrix(p.position);
    w.put_matrix(p.radius);
    w.put(p.species);
    w.put_matrix(p.velocity_na);
    w.put_matrix(p.omega_na);
    w.put(1.0 / world.control.rate);   // the repulsion amplitude F_R(0)/F_H

    const auto& q = world.pairs;
    w.tag("PAIR");
    w.put(q.i);
    w.put(q.j);
    for (const auto* m : {&q.r, &q.shift, &q.normal, &q.xi}) w.put_matrix(*m);
    w.put(q.distance);
    w.put(q.gap);
    w.put(q.tracked);
    w.put(q.contact);
    w.put(q.sliding);
    w.put(q.max_slip_speed);
    w.put(world.particle_pairs.start);
    w.put(world.particle_pairs.pair);
    w.put(world.particle_pairs.second);

    const auto& nb = world.neighbours;
    w.tag("NBRS");
    w.put_matrix(nb.position_at_build);
    w.put(nb.list_cutoff);
    w.put(nb.rebuilds);
    w.put<std::uint8_t>(nb.rebuilt_this_step);
    put_cell(w, nb.cell_at_build);

    const auto& in = world.integrator;
    w.tag("INTG");
    for (const auto* m : {&in.position_start, &in.velocity_pred, &in.omega_pred, &in.pair_r_start,
                          &in.pair_shift_start, &in.pair_normal_start, &in.xi_start})
        w.put_matrix(*m);
    w.put(in.contact_start);
    w.put(in.sliding_start);
    w.put(in.tracked_start);
    w.put(in.dt_pending);
    w.put(in.next_stop);
    w.put<std::uint8_t>(in.landed_on_stop);

    const auto& l = world.linear;
    w.tag("LINR");
    w.put<std::int32_t>(l.dofs_per_particle);
    w.put(l.pattern_version);
    w.put_matrix(l.solution);
    w.put(l.factored_values);
    w.put(l.factored_version);
    w.put_matrix(l.warm_split);
    w.put_matrix(l.warm_total);
    for (const auto& warm : l.warm_stage) w.put_matrix(warm);
    w.put<std::uint8_t>(l.refactor_next);
    for (std::uint64_t c : {l.analyses, l.factorisations, l.solves, l.pcg_solves, l.pcg_iterations, l.pcg_fallbacks})
        w.put(c);
    w.put<std::int32_t>(l.last_iterations);
    for (double s : {l.last_residual, l.seconds_assemble, l.seconds_analyse, l.seconds_factorise, l.seconds_solve,
                     l.seconds_pcg})
        w.put(s);
    w.put(l.factor_flops);
    w.put(l.factor_entries);
    w.put<std::int32_t>(l.switch_limit);

    const auto& st = world.stress;
    w.tag("STRS");
    for (const auto* m : {&st.hydrodynamic, &st.contact, &st.repulsive}) w.put_matrix(*m);
    w.put<std::uint8_t>(st.valid);
    w.put<std::int32_t>(st.contacts);
    w.put<std::int32_t>(st.sliding);
    w.put(st.max_overlap);
    w.put(st.max_stretch);

    const auto& k = world.stiffness;
    w.tag("STIF");
    for (double x : {k.kn, k.kt, k.window_start, k.largest_overlap, k.largest_stretch}) w.put(x);
    w.put(k.adjustments);

    const auto& c = world.control;
    w.tag("CTRL");
    w.put(c.rate);
    w.put(c.stress_target);
    w.put(c.floored);
    w.put(world.stress.rate);
    for (const auto& warm : world.linear.warm_stage_rate_free) w.put_matrix(warm);

    const auto& m = world.microstructure;
    w.tag("MICR");
    w.put(m.lab);
    w.put(m.principal);
    w.put(m.angles);
    w.put(m.frames);
    w.put(m.density_sum);
    w.put(m.particles_sum);
    w.put(m.order);
}

void get_world(BinaryReader& r, components::World& world, std::uint64_t n, std::uint64_t n_pairs, std::uint32_t version)
{
    const auto ni = static_cast<std::int64_t>(n), pi = static_cast<std::int64_t>(n_pairs);
    r.expect_tag("CLOK");
    world.clock.time = r.get<double>();
    world.clock.dt = r.get<double>();
    world.clock.step = r.get<std::int64_t>();

    r.expect_tag("CELL");
    get_cell(r, world.cell);

    auto& p = world.particles;
    r.expect_tag("PART");
    r.get_matrix(p.position, 3, ni);
    r.get_matrix(p.radius, ni, 1);
    r.get(p.species, n);
    r.get_matrix(p.velocity_na, 3, ni);
    r.get_matrix(p.omega_na, 3, ni);
    r.get<double>();   // 1 / rate; the rate itself is in CTRL (before version 6: the scene's, as set up)
    if (p.species.size() != n) r.fail("species of " + std::to_string(p.species.size()) + " particles");

    auto& q = world.pairs;
    r.expect_tag("PAIR");
    r.get(q.i, n_pairs);
    r.get(q.j, n_pairs);
    for (auto* m : {&q.r, &q.shift, &q.normal, &q.xi}) r.get_matrix(*m, 3, pi);
    r.get(q.distance, n_pairs);
    r.get(q.gap, n_pairs);
    r.get(q.tracked, n_pairs);
    r.get(q.contact, n_pairs);
    r.get(q.sliding, n_pairs);
    q.max_slip_speed = r.get<double>();
    for (std::size_t size : {q.i.size(), q.j.size(), q.distance.size(), q.gap.size(), q.tracked.size(),
                             q.contact.size(), q.sliding.size()})
        if (size != n_pairs) r.fail("a pair array of " + std::to_string(size) + " entries");
    for (std::size_t k = 0; k < n_pairs; ++k)
        if (q.i[k] < 0 || q.j[k] <= q.i[k] || static_cast<std::uint64_t>(q.j[k]) >= n)
            r.fail("pair " + std::to_string(k) + " joins particles " + std::to_string(q.i[k]) + " and " +
                   std::to_string(q.j[k]));
    auto& pp = world.particle_pairs;
    r.get(pp.start, n + 1);
    r.get(pp.pair, 2 * n_pairs);
    r.get(pp.second, 2 * n_pairs);
    if (pp.start.size() != n + 1 || pp.start.front() != 0 ||
        static_cast<std::size_t>(pp.start.back()) != pp.pair.size() || pp.pair.size() != pp.second.size())
        r.fail("the per-particle pair index is inconsistent");
    for (std::int32_t k : pp.pair)
        if (k < 0 || static_cast<std::uint64_t>(k) >= n_pairs) r.fail("per-particle index to pair " + std::to_string(k));

    auto& nb = world.neighbours;
    r.expect_tag("NBRS");
    r.get_matrix(nb.position_at_build, 3, ni);
    nb.list_cutoff = r.get<double>();
    nb.rebuilds = r.get<std::uint64_t>();
    nb.rebuilt_this_step = r.get<std::uint8_t>() != 0;
    get_cell(r, nb.cell_at_build);

    auto& in = world.integrator;
    r.expect_tag("INTG");
    for (auto* m : {&in.position_start, &in.velocity_pred, &in.omega_pred, &in.pair_r_start, &in.pair_shift_start,
                    &in.pair_normal_start, &in.xi_start})
        r.get_matrix(*m, 3, -1);
    r.get(in.contact_start, max_entries);
    r.get(in.sliding_start, max_entries);
    r.get(in.tracked_start, max_entries);
    in.dt_pending = r.get<double>();
    in.next_stop = r.get<double>();
    in.landed_on_stop = r.get<std::uint8_t>() != 0;

    auto& l = world.linear;
    r.expect_tag("LINR");
    l.dofs_per_particle = r.get<std::int32_t>();
    if (l.dofs_per_particle != 3 && l.dofs_per_particle != 6)
        r.fail(std::to_string(l.dofs_per_particle) + " degrees of freedom per particle");
    l.pattern_version = r.get<std::uint64_t>();
    r.get_matrix(l.solution, -1, -1);
    r.get(l.factored_values, max_entries);
    l.factored_version = r.get<std::uint64_t>();
    r.get_matrix(l.warm_split, -1, -1);
    r.get_matrix(l.warm_total, -1, 1);
    for (auto& warm : l.warm_stage) {
        if (version >= 2)
            r.get_matrix(warm, -1, 1);
        else
            warm.resize(0);
    }
    l.refactor_next = r.get<std::uint8_t>() != 0;
    for (std::uint64_t* c : {&l.analyses, &l.factorisations, &l.solves, &l.pcg_solves, &l.pcg_iterations,
                             &l.pcg_fallbacks})
        *c = r.get<std::uint64_t>();
    l.last_iterations = r.get<std::int32_t>();
    for (double* s : {&l.last_residual, &l.seconds_assemble, &l.seconds_analyse, &l.seconds_factorise,
                      &l.seconds_solve, &l.seconds_pcg})
        *s = r.get<double>();
    // Version 3: the cost model's inputs (absent before: the next pattern is analysed for them).
    l.factor_flops = version >= 3 ? r.get<double>() : 0.0;
    l.factor_entries = version >= 3 ? r.get<double>() : 0.0;
    l.switch_limit = version >= 4 ? r.get<std::int32_t>() : 0;

    auto& st = world.stress;
    r.expect_tag("STRS");
    for (auto* m : {&st.hydrodynamic, &st.contact, &st.repulsive}) r.get_matrix(*m, 3, 3);
    st.valid = r.get<std::uint8_t>() != 0;
    st.contacts = r.get<std::int32_t>();
    st.sliding = r.get<std::int32_t>();
    st.max_overlap = r.get<double>();
    // Version 5: the stretch and the stiffness feedback (before: the scene's fixed kn, kt, which
    // World::stiffness holds already).
    if (version >= 5) {
        st.max_stretch = r.get<double>();
        auto& k = world.stiffness;
        r.expect_tag("STIF");
        for (double* x : {&k.kn, &k.kt, &k.window_start, &k.largest_overlap, &k.largest_stretch}) *x = r.get<double>();
        k.adjustments = r.get<std::uint64_t>();
    }
    // Version 6: the rate as a number of its own and what holds it (before: 1 / the repulsion amplitude).
    if (version >= 6) {
        auto& c = world.control;
        r.expect_tag("CTRL");
        c.rate = r.get<double>();
        c.stress_target = r.get<double>();
        c.floored = r.get<std::int64_t>();
        world.stress.rate = r.get<double>();
        for (auto& warm : world.linear.warm_stage_rate_free) r.get_matrix(warm, -1, -1);
        if (!(c.rate > 0) || !(c.stress_target >= 0)) r.fail("rate " + std::to_string(c.rate));
    } else {
        world.stress.rate = world.control.rate;
    }

    auto& m = world.microstructure;
    r.expect_tag("MICR");
    const std::size_t cells = static_cast<std::size_t>(m.bins_per_axis()) * static_cast<std::size_t>(m.bins_per_axis());
    r.get(m.lab, cells);
    r.get(m.principal, cells);
    r.get(m.angles, static_cast<std::uint64_t>(m.angle_bins));
    if ((!m.lab.empty() && m.lab.size() != cells) || m.lab.size() != m.principal.size() ||
        (!m.angles.empty() && m.angles.size() != static_cast<std::size_t>(m.angle_bins)))
        r.fail("histograms of another size than the scene's g(r) bins");
    m.frames = r.get<std::uint64_t>();
    m.density_sum = r.get<double>();
    m.particles_sum = r.get<double>();
    m.order = r.get<double>();
}

void put_loop(BinaryWriter& w, const LoopState& s)
{
    w.tag("LOOP");
    w.put<std::int64_t>(s.output_index);
    w.put(s.next_snapshot);
    w.put(s.next_checkpoint);
    w.put(s.dt_since_output);
    w.put<std::int64_t>(s.steps_since_output);
    w.put<std::uint8_t>(s.pending_sample);
    w.put(s.wall_seconds);
    w.put(s.series_bytes);
    w.put(s.snapshot_bytes);
    w.put<std::uint64_t>(s.samples.size());
    for (const auto& sample : s.samples) put_sample(w, sample);
}

void get_loop(BinaryReader& r, LoopState& s, std::uint32_t version, const components::ContactStiffness& fixed,
              double rate)
{
    r.expect_tag("LOOP");
    s.output_index = r.get<std::int64_t>();
    s.next_snapshot = r.get<double>();
    s.next_checkpoint = r.get<double>();
    s.dt_since_output = r.get<double>();
    s.steps_since_output = r.get<std::int64_t>();
    s.pending_sample = r.get<std::uint8_t>() != 0;
    s.wall_seconds = r.get<double>();
    s.series_bytes = r.get<std::uint64_t>();
    s.snapshot_bytes = r.get<std::uint64_t>();
    const auto n = r.get<std::uint64_t>();
    if (n > max_entries) r.fail(std::to_string(n) + " samples");
    s.samples.assign(n, Sample{});
    for (auto& sample : s.samples) get_sample(r, sample, version, fixed, rate);
}

// The scene text without its comment lines: the header names the file the scene came from,
// and the same scene read from another path (the run folder's copy, say) is the same run.
// Version-1 checkpoints stored the header; it is dropped from theirs before comparing.
std::string without_comment_lines(const std::string& text)
{
    std::istringstream in(text);
    std::string line, out;
    while (std::getline(in, line))
        if (line.empty() || line[0] != '#') out += line + "\n";
    return out;
}

// The first line where two scene texts differ, for the mismatch message.
std::string first_difference(const std::string& a, const std::string& b)
{
    std::istringstream sa(a), sb(b);
    std::string la, lb;
    while (true) {
        const bool ga = static_cast<bool>(std::getline(sa, la)), gb = static_cast<bool>(std::getline(sb, lb));
        if (!ga && !gb) return "?";
        if (!ga || !gb || la != lb) return "checkpoint has '" + (ga ? la : std::string("(end)")) + "', scene has '" +
                                           (gb ? lb : std::string("(end)")) + "'";
    }
}

}  // namespace

namespace {

// `lines` inserted after the line that starts at the first "\n<anchor>" of a scene key.
std::string with_lines_after(const std::string& key, const std::string& anchor, const std::string& lines)
{
    const std::size_t at = key.find("\n" + anchor);
    if (at == std::string::npos) return key;
    const std::size_t end = key.find('\n', at + 1);
    std::string out = key;
    out.insert(end == std::string::npos ? out.size() : end, "\n" + lines);
    return out;
}

// The scene of a checkpoint from a build without numerics.contact_integrator: explicit springs
// without a spring bound on dt, the only kind that build had.
std::string with_contact_integrator(const std::string& key)
{
    if (key.find("\ncontact_integrator = ") != std::string::npos) return key;
    return with_lines_after(key, "integrator = ", "contact_integrator = \"explicit\"\nspring_dt_bound = 0.0");
}

// The scene of a checkpoint from a build without the stiffness feedback: kn = "auto" was the
// rate rule there, so the key reads auto_stiffness = "rate" (a resume passes that setting).
std::string with_auto_stiffness(const std::string& key)
{
    if (key.find("\nauto_stiffness = ") != std::string::npos) return key;
    PhysicsSpec defaults;
    if (key.find("\nkn = \"auto\"") != std::string::npos) defaults.auto_stiffness = model::AutoStiffness::rate;
    std::string lines = stiffness_feedback_lines(defaults);
    lines.pop_back();   // its last newline
    return with_lines_after(key, key.find("\nkt = ") != std::string::npos ? "kt = " : "kn = ", lines);
}

// The configuration line of a scene key as the run folder's copy names it: the particles of a
// resumed run come from the checkpoint, and the file they started from lies in the run folder
// under one name, wherever the scene that started the run pointed.
std::string with_run_folder_configuration(const std::string& key)
{
    const std::size_t at = key.find("\nconfig = ");
    if (at == std::string::npos) return key;
    const std::size_t end = key.find('\n', at + 1);
    std::string out = key;
    out.replace(at + 1, (end == std::string::npos ? out.size() : end) - at - 1,
                std::string("config = \"") + run_configuration_name + "\"");
    return out;
}

}  // namespace

std::string checkpoint_scene_key(const Scene& scene)
{
    Scene s = scene;
    if (s.particles.config) s.particles.config = run_configuration_name;
    s.output.dir = "";
    s.output.overwrite = false;
    s.numerics.threads = 0;
    s.output.checkpoint_interval = 0;
    return without_comment_lines(scene_to_toml(s));
}

void serialize_checkpoint(const components::World& world, const LoopState& loop, const std::string& scene_key, std::string& out)
{
    out.clear();
    BinaryWriter w(out);
    out.append(magic, sizeof magic);
    w.put(checkpoint_format_version);
    w.put<std::uint32_t>(0);
    w.put<std::uint64_t>(world.particles.size());
    w.put<std::uint64_t>(world.pairs.size());
    w.put<std::uint64_t>(0);   // payload size and checksum, filled in below
    w.put<std::uint64_t>(0);
    w.tag("SCEN");
    w.put(scene_key);
    put_world(w, world);
    put_loop(w, loop);
    w.tag("END.");
    const std::uint64_t size = out.size() - header_size;
    const std::uint64_t checksum = fnv1a64(out.data() + header_size, size);
    std::memcpy(out.data() + 32, &size, 8);
    std::memcpy(out.data() + 40, &checksum, 8);
}

std::string serialize_checkpoint(const components::World& world, const LoopState& loop, const std::string& scene_key)
{
    std::string out;
    serialize_checkpoint(world, loop, scene_key, out);
    return out;
}

namespace {

struct Verified {
    std::uint64_t n = 0, n_pairs = 0;
    std::uint32_t version = 0;
    const char* payload = nullptr;
    std::size_t size = 0;
};

// The header's checks: magic, version, sizes, checksum of the payload.
Verified verify(const std::string& bytes, const std::string& source)
{
    BinaryReader head(bytes.data(), std::min(bytes.size(), header_size), source);
    head.section("header");
    if (bytes.size() < header_size || std::memcmp(bytes.data(), magic, sizeof magic) != 0)
        head.fail("not a suspflow checkpoint: wrong magic or shorter than the header");
    for (std::size_t k = 0; k < sizeof magic; ++k) head.get<char>();
    const auto version = head.get<std::uint32_t>();
    if (version < oldest_checkpoint_format_version || version > checkpoint_format_version)
        head.fail("format version " + std::to_string(version) + "; this build reads versions " +
                  std::to_string(oldest_checkpoint_format_version) + " to " + std::to_string(checkpoint_format_version));
    head.get<std::uint32_t>();
    Verified v;
    v.version = version;
    v.n = head.get<std::uint64_t>();
    v.n_pairs = head.get<std::uint64_t>();
    const auto payload_size = head.get<std::uint64_t>(), checksum = head.get<std::uint64_t>();
    if (payload_size != bytes.size() - header_size)
        head.fail("payload of " + std::to_string(bytes.size() - header_size) + " bytes where the header says " +
                  std::to_string(payload_size) + " (truncated file?)");
    v.payload = bytes.data() + header_size;
    v.size = payload_size;
    if (fnv1a64(v.payload, v.size) != checksum) head.fail("checksum mismatch: the file is corrupted");
    if (v.n < 2 || v.n > max_entries || v.n_pairs > max_entries) head.fail("sizes " + std::to_string(v.n) + " particles");
    return v;
}

std::string read_whole(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) return {};
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Calls `use(bytes, path)` on checkpoint.bin, then on checkpoint.prev.bin if the first is
// missing or `use` throws a damage error; returns the path used.
template <class Use>
std::string with_loadable_checkpoint(const std::string& dir, Use use)
{
    std::string errors;
    for (const std::string name : {"checkpoint.bin", "checkpoint.prev.bin"}) {
        const std::string path = dir + "/" + name;
        if (!fs::exists(path)) {
            errors += (errors.empty() ? "" : "; ") + path + ": missing";
            continue;
        }
        try {
            use(read_whole(path), path);
            return path;
        } catch (const model::SceneMismatch&) {
            throw;   // not damage: the previous checkpoint belongs to the same run
        } catch (const model::Error& e) {
            errors += (errors.empty() ? "" : "; ") + std::string(e.what());
        }
    }
    throw model::Error("no checkpoint in " + dir + " loads: " + errors);
}

}  // namespace

void parse_checkpoint(const std::string& bytes, const std::string& source, const std::string& scene_key, components::World& world,
                      LoopState& loop)
{
    const Verified v = verify(bytes, source);
    BinaryReader r(v.payload, v.size, source);
    r.expect_tag("SCEN");
    const std::string stored =
        with_run_folder_configuration(with_auto_stiffness(with_contact_integrator(without_comment_lines(r.get_string()))));
    const std::string wanted = without_comment_lines(scene_key);
    if (stored != wanted)
        throw model::SceneMismatch(source + ": written for another scene (" + first_difference(stored, wanted) +
                    "); resume with the scene of that run or start a new run folder");
    get_world(r, world, v.n, v.n_pairs, v.version);
    get_loop(r, loop, v.version, world.stiffness, world.control.rate);
    r.expect_tag("END.");
    if (!r.done()) r.fail("bytes after the end marker");
}

Configuration checkpoint_configuration(const std::string& dir)
{
    Configuration config;
    with_loadable_checkpoint(dir, [&](const std::string& bytes, const std::string& path) {
        const Verified v = verify(bytes, path);
        BinaryReader r(v.payload, v.size, path);
        r.expect_tag("SCEN");
        r.get_string();
        r.expect_tag("CLOK");
        for (int k = 0; k < 2; ++k) r.get<double>();
        r.get<std::int64_t>();
        r.expect_tag("CELL");
        components::Cell cell;
        get_cell(r, cell);
        r.expect_tag("PART");
        Eigen::Matrix3Xd position;
        r.get_matrix(position, 3, static_cast<std::int64_t>(v.n));
        r.get_matrix(config.radius, static_cast<std::int64_t>(v.n), 1);
        config.lx = cell.lx;
        config.ly = cell.ly;
        config.lz = cell.lz;
        config.position.setZero(3, static_cast<Eigen::Index>(v.n));   // placeholders: the load overwrites them
    });
    return config;
}

void write_checkpoint(const std::string& dir, const std::string& bytes)
{
    const std::string path = dir + "/checkpoint.bin", tmp = path + ".tmp", prev = dir + "/checkpoint.prev.bin";
    write_durably(tmp, bytes);   // on failure the previous checkpoint stays as it was
    std::error_code ec;
    if (fs::exists(path, ec)) fs::rename(path, prev, ec);
    fs::rename(tmp, path, ec);
    if (ec) throw model::Error("cannot rename " + tmp + " to " + path + ": " + ec.message());
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
}

bool has_checkpoint(const std::string& dir)
{
    std::error_code ec;
    return fs::exists(dir + "/checkpoint.bin", ec) || fs::exists(dir + "/checkpoint.prev.bin", ec);
}

std::string load_checkpoint(const std::string& dir, const std::string& scene_key, components::World& world, LoopState& loop)
{
    return with_loadable_checkpoint(dir, [&](const std::string& bytes, const std::string& path) {
        components::World candidate = world;
        LoopState state;
        parse_checkpoint(bytes, path, scene_key, candidate, state);
        world = std::move(candidate);
        loop = std::move(state);
    });
}

}  // namespace io
