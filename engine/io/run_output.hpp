// run_output.hpp: the files of one run folder (design.md 7): the time series (one row per
// output time, header with names and units), extended XYZ snapshots with the deformed
// lattice, the resolved scene, and summary.json (time averages with block-average standard
// errors after the transient).  Files that must be complete are written to a temporary name
// and renamed.
#pragma once

#include "components/stress.hpp"
#include "engine/io/file_io.hpp"
#include "engine/io/gsd_file.hpp"
#include "engine/io/scene.hpp"
#include "components/world.hpp"

#include <memory>
#include <string>
#include <vector>

namespace io {

// One output row, in reported units (physics.md 1, 10).
struct Sample {
    double strain = 0;
    components::ResponseFunctions total, hydro, contact, repulsive;  // eta0 / eta0 eps_dot
    double viscosity = 0, n1 = 0, n2 = 0;   // shear: eta/eta0, N1, N2 /(eta0 eps_dot); extension: eta_E in viscosity
    double contacts_per_particle = 0, sliding_fraction = 0, max_overlap = 0, dt = 0;
    Eigen::Matrix3d sigma_repulsive_units = Eigen::Matrix3d::Zero();  // total stress in F_R(0)/a^2
    double residual = 0;                // latest solve: max relative residual over right-hand sides
    int solver_iterations = 0;          // latest solve: pcg iterations (0 = direct)
    double order = 0;                   // layer order of the output state (systems/microstructure)
    double max_stretch = 0;             // largest tangential spring stretch |xi| (a)
    double kn = 0, kt = 0;              // contact stiffnesses in use (F_H; physics.md 8.6)
    double rate = 0;                    // eps_dot / eps_dot0 of the state
    double stress = 0;                  // eps_dot kappa in F_R(0)/a^2 (what stress control holds)
};

// One stage of a sequence as summary.json reports it: its strain span and averaging window.
struct StageWindow {
    Stage stage;
    double start = 0, end = 0, window_start = 0;
};

// "shear", "extension" or "mixed (beta3 = 0.5)", for headers and messages.
std::string flow_label(const Scene& scene);

Sample make_sample(const components::World& world, const Scene& scene, double dt_in_use);

struct MeanSem {
    double mean = 0, sem = 0;
};

// Mean and standard error from block averages over contiguous blocks (up to 10 blocks).
MeanSem block_average(const std::vector<double>& values);

// Throws model::Error if `dir` exists, is not empty and overwrite is false.
void refuse_occupied_run_folder(const std::string& dir, bool overwrite);
// Throws model::Error, naming the folder, when a run could not write it: the folder, or the
// nearest folder above it that exists, is not a writable directory.  Writes nothing.
void check_run_folder_writable(const std::string& dir);
// The same check, then creates the folder.
void prepare_run_folder(const std::string& dir, bool overwrite);

class RunOutput {
public:
    // A new run: creates the files.  Resuming (`resume` holds the samples written and the
    // file sizes at the checkpoint): cuts timeseries.tsv and snapshots.xyz back to those sizes,
    // dropping rows written after the checkpoint (and a torn last line), and snapshots.gsd back
    // to as many frames as snapshots.xyz then holds, and appends.
    RunOutput(const Scene& scene, const std::string& dir, const std::vector<Sample>* resume_samples = nullptr,
              std::uint64_t series_bytes = 0, std::uint64_t snapshot_bytes = 0);
    void write_sample(const Sample& s);
    void write_snapshot(const components::World& world);
    // summary.json: averages of the samples with strain >= transient.
    // A sequence adds `stages`: each stage's averages over its own window.
    void write_summary(double transient, long steps, double wall_seconds, const components::World& world,
                       const std::vector<StageWindow>& stages = {});
    // pair_distribution_{lab,principal}.tsv and contact_angles.tsv from world.microstructure.
    void write_microstructure(const components::World& world);
    const std::vector<Sample>& samples() const { return samples_; }
    std::uint64_t series_bytes() const;
    std::uint64_t snapshot_bytes() const;
    const std::string& dir() const { return dir_; }

private:
    const Scene& scene_;
    std::string dir_;
    AppendFile series_, snapshots_;
    std::unique_ptr<GsdFile> gsd_;   // output.gsd: the snapshots as HOOMD-blue frames
    std::vector<Sample> samples_;
};


}  // namespace io
