#include "engine/io/run_output.hpp"

#include "engine/io/gsd_snapshot.hpp"

#include "engine/model/error.hpp"
#include "engine/io/file_io.hpp"
#include "engine/io/run_configuration.hpp"
#include "engine/io/run_lock.hpp"
#include "engine/io/scene_parser.hpp"
#include "engine/model/units.hpp"

#include <unistd.h>

#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace io {

namespace fs = std::filesystem;

std::string flow_label(const Scene& scene)
{
    if (scene.flow == model::FlowType::shear) return "shear";
    if (scene.flow == model::FlowType::extension) return "extension";
    std::ostringstream o;
    o << "mixed (beta3 = " << scene.beta3 << ")";
    return o.str();
}

Sample make_sample(const components::World& world, const Scene& scene, double dt_in_use)
{
    Sample s;
    s.strain = world.clock.time;
    const auto& st = world.stress;
    const Eigen::Matrix3d total = st.total();
    s.total = model::response_functions(model::stress_in_eta0_epsdot(total), world.flow);
    s.hydro = model::response_functions(model::stress_in_eta0_epsdot(st.hydrodynamic), world.flow);
    s.contact = model::response_functions(model::stress_in_eta0_epsdot(st.contact), world.flow);
    s.repulsive = model::response_functions(model::stress_in_eta0_epsdot(st.repulsive), world.flow);
    if (scene.flow == model::FlowType::shear) {
        const auto f = model::shear_functions(s.total);
        s.viscosity = f.viscosity;
        s.n1 = f.n1;
        s.n2 = f.n2;
    } else {
        s.viscosity = model::extensional_viscosity(s.total);
    }
    const double n = static_cast<double>(world.particles.size());
    s.contacts_per_particle = 2.0 * st.contacts / n;
    s.sliding_fraction = st.contacts > 0 ? static_cast<double>(st.sliding) / st.contacts : 0.0;
    s.max_overlap = st.max_overlap;
    s.max_stretch = st.max_stretch;
    s.kn = world.stiffness.kn;
    s.kt = world.stiffness.kt;
    s.dt = dt_in_use;
    s.residual = world.linear.last_residual;
    s.solver_iterations = world.linear.last_iterations;
    s.order = world.microstructure.order;
    // At rest the solve's units are those of Pe = 1 (model::unit_rate): the stresses convert at
    // that rate, and the row records the rate the flow has, 0.
    s.stress = model::dissipative_stress(s.total.kappa, st.rate);
    s.sigma_repulsive_units = model::stress_in_repulsive_units(total, st.rate);
    s.rate = world.flow.eps_dot > 0 ? st.rate : 0.0;
    return s;
}

MeanSem block_average(const std::vector<double>& v)
{
    MeanSem r;
    if (v.empty()) return {std::nan(""), std::nan("")};
    double sum = 0;
    for (double x : v) sum += x;
    r.mean = sum / static_cast<double>(v.size());
    const std::size_t blocks = std::min<std::size_t>(10, v.size());
    if (blocks < 2) {
        r.sem = std::nan("");
        return r;
    }
    std::vector<double> means(blocks, 0.0);
    for (std::size_t b = 0; b < blocks; ++b) {
        const std::size_t lo = b * v.size() / blocks, hi = (b + 1) * v.size() / blocks;
        for (std::size_t k = lo; k < hi; ++k) means[b] += v[k];
        means[b] /= static_cast<double>(hi - lo);
    }
    double var = 0;
    for (double m : means) var += (m - r.mean) * (m - r.mean);
    var /= static_cast<double>(blocks - 1);
    r.sem = std::sqrt(var / static_cast<double>(blocks));
    return r;
}

void refuse_occupied_run_folder(const std::string& dir, bool overwrite)
{
    std::error_code ec;
    bool occupied = false;
    if (fs::is_directory(dir, ec))
        for (const auto& entry : fs::directory_iterator(dir, ec))
            if (entry.path().filename() != run_lock_name) occupied = true;   // the lock alone is no run
    if (occupied && !overwrite)
        throw model::Error("run folder " + dir +
                    " exists and is not empty; choose another --out, pass --overwrite to replace it, or --resume to "
                    "continue the run in it");
}

void check_run_folder_writable(const std::string& dir)
{
    std::error_code ec;
    fs::path at = fs::absolute(fs::path(dir), ec);
    while (!fs::exists(at, ec) && at.has_parent_path() && at.parent_path() != at) at = at.parent_path();
    const bool is_folder = fs::is_directory(at, ec);
    if (!is_folder || ::access(at.c_str(), W_OK | X_OK) != 0)
        throw model::Error("run folder " + dir + " cannot be written: " + at.string() +
                           (is_folder ? " is not writable" : " is not a folder") + "; choose another --out");
}

void prepare_run_folder(const std::string& dir, bool overwrite)
{
    refuse_occupied_run_folder(dir, overwrite);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw model::Error("cannot create run folder " + dir + ": " + ec.message());
}

namespace {

// Cuts a file back to the size it had at the checkpoint; it may not be shorter.
void cut_back(const std::string& path, std::uint64_t size)
{
    std::error_code ec;
    const auto now = fs::exists(path, ec) ? fs::file_size(path, ec) : 0;
    if (ec || now < size)
        throw model::Error(path + " has " + std::to_string(now) + " bytes but the checkpoint recorded " +
                    std::to_string(size) + ": the run folder was changed since; cannot resume");
    fs::resize_file(path, size, ec);
    if (ec) throw model::Error("cannot truncate " + path + ": " + ec.message());
}

// The frames of an extended XYZ file: its first line's particle count sets the frame length.
long xyz_frames(const std::string& path)
{
    std::ifstream in(path);
    std::string line;
    long lines = 0, n = -1;
    while (std::getline(in, line)) {
        if (n < 0) n = std::stol(line);
        ++lines;
    }
    return n < 0 ? 0 : lines / (n + 2);
}

}  // namespace

RunOutput::RunOutput(const Scene& scene, const std::string& dir, const std::vector<Sample>* resume_samples,
                     std::uint64_t series_bytes, std::uint64_t snapshot_bytes)
    : scene_(scene), dir_(dir)
{
    write_file_atomically(dir + "/scene.toml", scene_to_toml(scene_as_recorded_in(scene, dir)));
    const std::string series = dir + "/timeseries.tsv", snapshots = dir + "/snapshots.xyz";
    if (resume_samples) {
        samples_ = *resume_samples;
        cut_back(series, series_bytes);
        series_.open(series, false);
        if (scene.output.snapshot_interval > 0) {
            cut_back(snapshots, snapshot_bytes);
            snapshots_.open(snapshots, false);
        }
        if (scene.output.gsd)
            gsd_ = std::make_unique<GsdFile>(dir + "/snapshots.gsd", gsd_snapshot_names(), "hoomd", gsd_hoomd_schema,
                                             xyz_frames(snapshots));
        return;
    }
    series_.open(series, true);
    const bool shear = scene.flow == model::FlowType::shear, extension = scene.flow == model::FlowType::extension;
    // The viscometric columns of the flow: eta, N1, N2 in shear, eta_E in extension, none between.
    const std::string viscous = shear ? "eta\tN1\tN2\t" : extension ? "eta_E\t" : "";
    std::ostringstream header;
    // Column names are summary.json's keys for the same quantities (docs/outputs.md).
    header << "# suspflow time series; flow " << flow_label(scene) << ", ";
    if (!scene.stages.empty())
        header << scene.stages.size() << " stages (summary.json lists them)";
    else if (scene.control == model::Control::stress)
        header << "stress eps_dot kappa = " << scene.stress << " F_R(0)/a^2 (the rate follows)";
    else if (scene.rate == 0)
        header << "at rest (Pe = 0): strain counts time in 6 pi eta0 a^3/kT, and kappa, lambda0, lambda3, pressure"
               << " are the stress's projections in kT/(12 pi a^3)";
    else
        header << "rate eps_dot/eps_dot0 = " << scene.rate;
    header
            << "\n# units: strain = 2 eps_dot t; kappa, lambda0, lambda3" << (shear ? ", eta" : extension ? ", eta_E" : "")
            << " in eta0; pressure" << (shear ? ", N1, N2" : "") << " in eta0 eps_dot; angle in degrees;"
            << " contacts_per_particle = 2 contacts / N; max_overlap in a; dt in strain;"
            << " residual: relative residual of the latest solve; order: largest |sum exp(i k.x)|/N over the"
            << " cell's in-plane reciprocal vectors of wavelength 1.5-2.5 a; max_stretch in a; kn, kt in F_H;"
            << " s??_FR: total stress in F_R(0)/a^2 (lab frame); rate: eps_dot/eps_dot0; stress: eps_dot kappa in"
            << " F_R(0)/a^2; docs/outputs.md defines every column\n";
    header << "strain\tkappa\tlambda0\tlambda3\tangle\tpressure\t" << viscous
            << "kappa_hydro\tkappa_contact\tkappa_repulsive\tpressure_contact\tpressure_repulsive"
            << "\tcontacts_per_particle\tsliding_fraction\tmax_overlap\tdt"
            << "\tsxx_FR\tsyy_FR\tszz_FR\tsxy_FR\tsxz_FR\tsyz_FR\tresidual\tpcg_iterations\torder\tmax_stretch\tkn\tkt"
            << "\trate\tstress\n";
    series_.append(header.str());
    if (scene.output.snapshot_interval > 0) snapshots_.open(snapshots, true);
    if (scene.output.gsd) gsd_ = std::make_unique<GsdFile>(dir + "/snapshots.gsd", gsd_snapshot_names(), "hoomd", gsd_hoomd_schema);
}

std::uint64_t RunOutput::series_bytes() const
{
    return series_.size();
}

std::uint64_t RunOutput::snapshot_bytes() const
{
    return snapshots_.size();
}

void RunOutput::write_sample(const Sample& s)
{
    samples_.push_back(s);
    std::ostringstream line;
    line << std::setprecision(10);
    line << s.strain << '\t' << s.total.kappa << '\t' << s.total.lambda0 << '\t' << s.total.lambda3 << '\t'
         << s.total.angle * 180.0 / model::pi << '\t' << s.total.pressure;
    if (scene_.flow != model::FlowType::mixed) line << '\t' << s.viscosity;
    if (scene_.flow == model::FlowType::shear) line << '\t' << s.n1 << '\t' << s.n2;
    line << '\t' << s.hydro.kappa << '\t' << s.contact.kappa << '\t' << s.repulsive.kappa << '\t' << s.contact.pressure
         << '\t' << s.repulsive.pressure << '\t' << s.contacts_per_particle << '\t' << s.sliding_fraction << '\t'
         << s.max_overlap << '\t' << s.dt;
    const auto& f = s.sigma_repulsive_units;
    line << '\t' << f(0, 0) << '\t' << f(1, 1) << '\t' << f(2, 2) << '\t' << f(0, 1) << '\t' << f(0, 2) << '\t'
         << f(1, 2) << '\t' << s.residual << '\t' << s.solver_iterations << '\t' << s.order << '\t'
         << s.max_stretch << '\t' << s.kn << '\t' << s.kt << '\t' << s.rate << '\t' << s.stress << '\n';
    // One write per row, so readers never see a partial line except a torn last one.
    series_.append(line.str());
}

void RunOutput::write_snapshot(const components::World& world)
{
    if (!snapshots_.is_open()) return;
    const auto& b = world.cell.basis;
    const Eigen::Matrix3d inverse = b.inverse();
    std::ostringstream out;
    out << std::setprecision(12) << world.particles.size() << "\nLattice=\"";
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) out << b(r, c) << (c == 2 && r == 2 ? "" : " ");
    // "type", not "species": readers such as ASE take species for chemical symbols.
    out << "\" Origin=\"0 0 0\" Properties=type:S:1:pos:R:3:radius:R:1 strain=" << world.clock.time << "\n";
    for (std::size_t k = 0; k < world.particles.size(); ++k) {
        const auto c = static_cast<Eigen::Index>(k);
        const Eigen::Vector3d x = into_cell(b, inverse, world.particles.position.col(c), 0.0);   // inside the Lattice's cell
        out << (world.particles.species[k] ? "B " : "A ") << x[0] << ' ' << x[1] << ' ' << x[2] << ' '
            << world.particles.radius[c] << '\n';
    }
    snapshots_.append(out.str());
    if (gsd_) gsd_->append(gsd_snapshot(world));
}

namespace {

std::string json_number(double x)
{
    return std::isfinite(x) ? (std::ostringstream() << std::setprecision(12) << x).str() : std::string("null");
}

void write_entry(std::ostringstream& j, const std::string& indent, const char* name, MeanSem m)
{
    j << indent << "\"" << name << "\": {\"mean\": " << json_number(m.mean) << ", \"sem\": " << json_number(m.sem)
      << "},\n";
}

// Mean and block sem of get(sample) over the window's samples.
template <class Get>
MeanSem average_over(const std::vector<const Sample*>& window, Get get)
{
    std::vector<double> v;
    for (const Sample* s : window) v.push_back(get(*s));
    return block_average(v);
}

// The averaged entries of summary.json over `window`, each line led by `indent`.
void write_averages(std::ostringstream& j, const std::vector<const Sample*>& window, const std::vector<Sample>& all,
                    model::FlowType flow, const std::string& indent)
{
    auto stat = [&](auto get) { return average_over(window, get); };
    auto entry = [&](const char* name, MeanSem m) { write_entry(j, indent, name, m); };
    const bool shear = flow == model::FlowType::shear, extension = flow == model::FlowType::extension;
    entry("kappa", stat([](const Sample& s) { return s.total.kappa; }));
    entry("lambda0", stat([](const Sample& s) { return s.total.lambda0; }));
    entry("lambda3", stat([](const Sample& s) { return s.total.lambda3; }));
    entry("angle", stat([](const Sample& s) { return s.total.angle * 180.0 / model::pi; }));
    entry("pressure", stat([](const Sample& s) { return s.total.pressure; }));
    if (shear || extension) entry(shear ? "eta" : "eta_E", stat([](const Sample& s) { return s.viscosity; }));
    if (shear) {
        entry("N1", stat([](const Sample& s) { return s.n1; }));
        entry("N2", stat([](const Sample& s) { return s.n2; }));
    }
    entry("kappa_hydro", stat([](const Sample& s) { return s.hydro.kappa; }));
    entry("kappa_contact", stat([](const Sample& s) { return s.contact.kappa; }));
    entry("kappa_repulsive", stat([](const Sample& s) { return s.repulsive.kappa; }));
    entry("pressure_contact", stat([](const Sample& s) { return s.contact.pressure; }));
    entry("pressure_repulsive", stat([](const Sample& s) { return s.repulsive.pressure; }));
    entry("contacts_per_particle", stat([](const Sample& s) { return s.contacts_per_particle; }));
    entry("sliding_fraction", stat([](const Sample& s) { return s.sliding_fraction; }));
    entry("max_overlap", stat([](const Sample& s) { return s.max_overlap; }));
    entry("order", stat([](const Sample& s) { return s.order; }));
    double worst = 0;
    for (const auto& s : all) worst = std::max(worst, s.max_overlap);
    j << indent << "\"max_overlap_whole_run\": " << worst << ",\n";
    entry("max_stretch", stat([](const Sample& s) { return s.max_stretch; }));
    entry("kn", stat([](const Sample& s) { return s.kn; }));
    entry("kt", stat([](const Sample& s) { return s.kt; }));
}

MeanSem average_rate(const std::vector<const Sample*>& window)
{
    return average_over(window, [](const Sample& s) { return s.rate; });
}

std::vector<const Sample*> samples_between(const std::vector<Sample>& samples, double from, double to)
{
    std::vector<const Sample*> window;
    for (const auto& s : samples)
        if (s.strain >= from - 1e-12 && s.strain <= to + 1e-12) window.push_back(&s);
    return window;
}

}  // namespace

void RunOutput::write_summary(double transient, long steps, double wall_seconds, const components::World& world,
                              const std::vector<StageWindow>& stages)
{
    const std::vector<const Sample*> window = samples_between(samples_, transient, world.clock.time);
    std::ostringstream j;
    j << std::setprecision(12);
    const bool shear = scene_.flow == model::FlowType::shear, extension = scene_.flow == model::FlowType::extension;
    j << "{\n  \"flow\": \"" << (shear ? "shear" : extension ? "extension" : "mixed") << "\",\n";
    if (scene_.flow == model::FlowType::mixed) j << "  \"beta3\": " << scene_.beta3 << ",\n";
    // The rate: the one imposed, or under stress control the window's mean (rate_sem below).
    const bool stressed = scene_.stages.empty() && scene_.control == model::Control::stress;
    const MeanSem rate = stressed ? average_rate(window) : MeanSem{scene_.rate, 0.0};
    j << "  \"rate\": " << json_number(rate.mean) << ",\n";
    j << "  \"control\": \"" << (!scene_.stages.empty() ? "sequence" : stressed ? "stress" : "rate") << "\",\n";
    if (stressed) j << "  \"stress\": " << scene_.stress << ",\n  \"rate_sem\": " << json_number(rate.sem) << ",\n";
    j << "  \"n_particles\": " << world.particles.size() << ",\n";
    // The suspension as it ran, measured from the particles and the cell (so a run from a
    // configuration file is grouped with generated ones): phi, a2/a1, the large spheres' share.
    {
        const auto& a = world.particles.radius;
        double solid = 0, large = 0;
        const double a_min = a.size() ? a.minCoeff() : 1.0, a_max = a.size() ? a.maxCoeff() : 1.0;
        for (Eigen::Index k = 0; k < a.size(); ++k) {
            const double v = 4.0 / 3.0 * model::pi * a[k] * a[k] * a[k];
            solid += v;
            if (a_max > a_min && a[k] == a_max) large += v;
        }
        j << "  \"phi\": " << solid / world.cell.volume() << ",\n  \"size_ratio\": " << a_max / a_min
          << ",\n  \"large_volume_fraction\": " << (solid > 0 ? large / solid : 0.0) << ",\n";
    }
    // The rate's force unit F_0 (physics.md 1, 5.5): the repulsion's, or without it the critical load's.
    const auto& ph = scene_.physics;
    std::ostringstream critical;
    critical << "F_CL/" << ph.critical_load;
    const bool repulsive_unit = ph.repulsion || !model::is_critical_load(ph.friction);
    const std::string force_unit = repulsive_unit ? "F_R(0)" : ph.critical_load == 1.0 ? "F_CL" : critical.str();
    std::string rate_unit = "rate in eps_dot0" + (repulsive_unit ? "" : " = " + force_unit + "/(12 pi eta0 a^2)");
    std::string stress_unit = force_unit + "/a^2";
    if (ph.brownian) {   // F_0 = kT / a, and the rate is the Peclet number (physics.md 16)
        rate_unit = "rate: Pe = 6 pi eta0 a^3 gamma_dot_ref/kT";
        if (scene_.rate == 0)
            rate_unit += " = 0, at rest: strain is time in 6 pi eta0 a^3/kT, kappa, lambda0, lambda3, pressure in kT/(12 pi a^3)";
        stress_unit = "kT/a^3";
    }
    j << "  \"units\": \"kappa, lambda0, lambda3" << (shear ? ", eta" : extension ? ", eta_E" : "") << " in eta0; pressure"
      << (shear ? ", N1, N2" : "") << " in eta0 eps_dot; angle in degrees; overlap, stretch in a; kn, kt in F_H; "
      << rate_unit << "; stress (eps_dot kappa) in " << stress_unit << "\",\n";
    write_averages(j, window, samples_, scene_.flow, "  ");
    j << "  \"kn_final\": " << world.stiffness.kn << ",\n  \"kt_final\": " << world.stiffness.kt
      << ",\n  \"stiffness_adjustments\": " << world.stiffness.adjustments << ",\n";
    double residual = 0;
    for (const auto& s : samples_) residual = std::max(residual, s.residual);
    j << "  \"max_residual_sampled\": " << residual << ",\n";
    j << "  \"averaging_window\": [" << transient << ", " << world.clock.time << "],\n";
    j << "  \"samples_averaged\": " << window.size() << ",\n";
    j << "  \"strain\": " << world.clock.time << ",\n  \"steps\": " << steps << ",\n";
    j << "  \"wall_seconds\": " << wall_seconds << ",\n";
    j << "  \"factorisations\": " << world.linear.factorisations << ",\n  \"analyses\": " << world.linear.analyses << ",\n";
    j << "  \"neighbour_rebuilds\": " << world.neighbours.rebuilds << ",\n";
    j << "  \"microstructure_frames\": " << world.microstructure.frames << ",\n";
    j << "  \"pcg_solves\": " << world.linear.pcg_solves << ",\n  \"pcg_iterations\": " << world.linear.pcg_iterations
      << ",\n  \"pcg_fallbacks\": " << world.linear.pcg_fallbacks << ",\n";
    // Direct-path solves, and the automatic solver's latest iteration limit by cost (0 when it
    // does not switch by cost), so a run says which path its solves took.
    j << "  \"direct_solves\": " << world.linear.solves << ",\n  \"switch_limit\": " << world.linear.switch_limit
      << ",\n";
    if (!stages.empty()) {
        j << "  \"stages\": [\n";
        for (std::size_t k = 0; k < stages.size(); ++k) {
            const StageWindow& st = stages[k];
            const auto in_stage = samples_between(samples_, st.window_start, st.end);
            const bool held_stress = st.stage.control == model::Control::stress;
            j << "    {\n      \"control\": \"" << (held_stress ? "stress" : "rate") << "\",\n      \"target\": "
              << st.stage.value << ",\n      \"strain\": [" << st.start << ", " << st.end
              << "],\n      \"averaging_window\": [" << st.window_start << ", " << st.end
              << "],\n      \"samples_averaged\": " << in_stage.size() << ",\n";
            write_entry(j, "      ", "rate", average_rate(in_stage));
            write_entry(j, "      ", "stress", average_over(in_stage, [](const Sample& s) { return s.stress; }));
            std::ostringstream entries;
            entries << std::setprecision(12);
            write_averages(entries, in_stage, samples_, scene_.flow, "      ");
            std::string text = entries.str();
            text.resize(text.size() - 2);   // the last entry's ",\n"
            j << text << "\n    }" << (k + 1 < stages.size() ? "," : "") << "\n";
        }
        j << "  ],\n";
    }
    j << "  \"version\": \"suspflow " SUSPFLOW_VERSION "\"\n}\n";
    write_file_atomically(dir_ + "/summary.json", j.str());
}

}  // namespace io
