// microstructure_output.cpp: the microstructure files of a run folder (physics.md 11).
// g(r1, r2) = count / (sum over frames of N n) / (bin^2 * 2 slice), so g -> 1 for an
// uncorrelated fluid; g_c(theta) = count / (sum over frames of N) / dtheta, per particle and
// radian.  Both written atomically (temporary file, then rename).
#include "engine/io/run_output.hpp"
#include "engine/model/units.hpp"

#include <iomanip>
#include <sstream>

namespace io {

namespace {

std::string pair_distribution_text(const components::Microstructure& m, const std::vector<std::uint64_t>& counts,
                                   const char* frame)
{
    const int nb = m.bins_per_axis();
    const double norm = m.density_sum * m.bin * m.bin * 2.0 * m.slice;
    std::ostringstream o;
    o << "# suspflow pair distribution g(r1, r2) in the flow-plane slice |r . d3| < slice; " << frame << "\n";
    o << "# rows: r2 bins ascending from -range; columns: r1 bins ascending from -range; lengths in a\n";
    o << "# bin = " << m.bin << " range = " << m.range << " slice = " << m.slice << " frames = " << m.frames << "\n";
    o << std::setprecision(6);
    for (int r = 0; r < nb; ++r) {
        for (int c = 0; c < nb; ++c) {
            const auto k = static_cast<std::size_t>(r) * static_cast<std::size_t>(nb) + static_cast<std::size_t>(c);
            const double count = k < counts.size() ? static_cast<double>(counts[k]) : 0.0;
            o << (c ? "\t" : "") << (norm > 0 ? count / norm : 0.0);
        }
        o << '\n';
    }
    return o.str();
}

}  // namespace

void RunOutput::write_microstructure(const components::World& world)
{
    const auto& m = world.microstructure;
    write_file_atomically(dir_ + "/pair_distribution_lab.tsv",
                          pair_distribution_text(m, m.lab, "lab frame (r1 = x, r2 = y)"));
    write_file_atomically(dir_ + "/pair_distribution_principal.tsv",
                          pair_distribution_text(m, m.principal, "principal frame (r1 = d1 extension, r2 = d2 compression)"));

    const double width = 2.0 * model::pi / m.angle_bins;
    std::ostringstream o;
    o << "# suspflow angular distribution of near contacts (r < " << m.contact_factor
      << " (a_i + a_j)), theta from d1 towards d2, each pair at theta and theta + pi\n";
    o << "# g_c per particle per radian (integral = near-contact neighbours per particle); frames = " << m.frames << "\n";
    o << "theta_deg\tg_c\tcount\n" << std::setprecision(6);
    for (int k = 0; k < m.angle_bins; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        const std::uint64_t count = kk < m.angles.size() ? m.angles[kk] : 0;
        const double g = m.particles_sum > 0 ? static_cast<double>(count) / (m.particles_sum * width) : 0.0;
        o << (-180.0 + (k + 0.5) * 360.0 / m.angle_bins) << '\t' << g << '\t' << count << '\n';
    }
    write_file_atomically(dir_ + "/contact_angles.tsv", o.str());
}

}  // namespace io
