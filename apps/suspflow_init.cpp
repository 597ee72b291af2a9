// suspflow_init.cpp: the suspflow-init command: writes a random overlap-free configuration
// (engine/packing/packing.hpp, physics.md 12) to a file in the format of engine/io/configuration.hpp.
// Errors go to stderr as one "suspflow-init: <message>" line, exit status 2.
#include "engine/model/cell_geometry.hpp"
#include "engine/io/configuration.hpp"
#include "engine/model/error.hpp"
#include "engine/packing/packing.hpp"
#include "engine/io/scene.hpp"

#include <CLI/CLI.hpp>
#include <oneapi/tbb/global_control.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

namespace {

// Verlet skin assumed for the thin-box check: the default numerics.skin.
const double typical_skin = io::NumericsSpec{}.skin;

// "5:5:1" -> {5, 5, 1}; every entry a positive finite number.
std::array<double, 3> parse_aspect(const std::string& text)
{
    std::array<double, 3> aspect{};
    std::size_t begin = 0;
    for (int d = 0; d < 3; ++d) {
        const std::size_t end = d < 2 ? text.find(':', begin) : text.size();
        if (end == std::string::npos) break;
        const std::string part = text.substr(begin, end - begin);
        std::size_t used = 0;
        try {
            aspect[d] = std::stod(part, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != part.size() || !(aspect[d] > 0) || !std::isfinite(aspect[d]))
            throw model::Error("--aspect " + text +
                                " is not valid; expected three positive numbers Lx:Ly:Lz such as 5:5:1");
        begin = end + 1;
        if (d == 2) return aspect;
    }
    throw model::Error("--aspect " + text +
                        " is not valid; expected three positive numbers Lx:Ly:Lz such as 5:5:1");
}

std::string fmt(double v, int digits = 6)
{
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"suspflow-init: write a random overlap-free packing of mono- or bidisperse "
                 "spheres (physics.md 12) as a configuration file"};
    io::GeneratorSpec spec;
    std::string aspect_text = "5:5:1";
    std::string out;
    double lub_max_gap = 0.5;
    int threads = 0;
    bool overwrite = false;

    app.add_option("--n", spec.n, "number of particles (>= 2)")->capture_default_str();
    app.add_option("--phi", spec.phi, "solid volume fraction")->capture_default_str();
    app.add_option("--size-ratio", spec.size_ratio, "a2/a1 >= 1 (1: monodisperse)")
        ->capture_default_str();
    app.add_option("--large-volume-fraction", spec.large_volume_fraction,
                   "phi2/phi of the large species")
        ->capture_default_str();
    auto* aspect_option = app.add_option("--aspect", aspect_text,
                                         "box aspect Lx:Ly:Lz (unset: 5:5:1, its third entry raised when N is "
                                         "too small for that box)")
                              ->capture_default_str();
    std::optional<double> beta3;
    app.add_option("--beta3", beta3,
                   "for a mixed flow (suspflow-mixed): shape the flow plane as that flow's cell starts, "
                   "Lx/Ly = its aspect at this beta3 (0 <= beta3 < 1), keeping the aspect's area");
    app.add_option("--seed", spec.seed, "random seed")->capture_default_str();
    app.add_option("--out", out, "configuration file to write")->required();
    app.add_option("--lub-max-gap", lub_max_gap,
                   "h_max of the runs this configuration is for; with the default skin 0.2 it "
                   "sets the interaction range (2 + h_max) * size_ratio + 0.2 a that the "
                   "thinnest box edge must hold twice")
        ->capture_default_str();
    app.add_option("--threads", threads, "worker threads (0: all cores)")->capture_default_str();
    app.add_flag("--overwrite", overwrite, "replace an existing output file");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // --help is a "successful" parse error: print the usage and exit 0.
        if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
        std::cerr << "suspflow-init: " << e.what() << "\n";
        return 2;
    }

    try {
        const auto start = std::chrono::steady_clock::now();
        spec.aspect = parse_aspect(aspect_text);
        if (!(lub_max_gap > 0) || !std::isfinite(lub_max_gap))
            throw model::Error("--lub-max-gap " + fmt(lub_max_gap) +
                                " is out of range; expected h_max > 0");
        if (threads < 0)
            throw model::Error("--threads " + std::to_string(threads) +
                                " is out of range; expected 0 (all cores) or more");
        if (std::filesystem::exists(out) && !overwrite)
            throw model::Error(out + " exists; pass --overwrite to replace it");
        const auto dir = std::filesystem::path(out).parent_path();
        if (!dir.empty() && !std::filesystem::is_directory(dir))
            throw model::Error(out + ": folder " + dir.string() + " does not exist");

        std::unique_ptr<tbb::global_control> limit;
        if (threads > 0)
            limit = std::make_unique<tbb::global_control>(
                tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));

        // Range of the widest tracked pair (two large spheres, physics.md 4.2) plus the skin.
        const double interaction_range = (2.0 + lub_max_gap) * spec.size_ratio + typical_skin;
        if (beta3) {
            if (!(*beta3 >= 0 && *beta3 < 1))
                throw model::Error("--beta3 " + fmt(*beta3) + " is out of range; expected 0 <= beta3 < 1");
            const double area = spec.aspect[0] * spec.aspect[1], ratio = model::mixed_aspect(*beta3);
            spec.aspect = {std::sqrt(area * ratio), std::sqrt(area / ratio), spec.aspect[2]};
        }
        if (aspect_option->count() == 0)
            if (const auto note = packing::thicken_thin_box(spec, interaction_range))
                std::cerr << "suspflow-init: note: " << *note << '\n';
        const auto config = packing::generate_packing(spec, interaction_range);
        io::write_configuration(out, config);

        const auto counts = packing::species_counts(spec);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::cout << out << ": N = " << spec.n << " (N1 = " << counts.small
                  << ", N2 = " << counts.large << "), box " << fmt(config.lx) << " x "
                  << fmt(config.ly) << " x " << fmt(config.lz) << " a, max overlap "
                  << fmt(io::max_surface_overlap(config), 3) << " a, " << fmt(seconds, 3)
                  << " s\n";
    } catch (const model::Error& e) {
        std::cerr << "suspflow-init: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "suspflow-init: " << e.what() << "\n";
        return 2;
    }
    return 0;
}
