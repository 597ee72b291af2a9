// checkpoint.hpp: versioned binary checkpoints for exact resume (design.md 7).
// A checkpoint holds every piece of state that the next step reads: particles, cell (LE shift
// or KR basis and strain since the remap), the pair list with its contact springs and states,
// the neighbour bookkeeping, clock, integrator, the solver's carried state (factored matrix,
// warm starts), stress, the contact stiffnesses and their feedback, microstructure histograms, and the run loop's own state (output
// schedule, the samples averaged so far, the sizes of the output files).  What it leaves out
// (pair forces, the numeric factor) is a pure function of it: StepProgram::restore rebuilds it.
//
// File layout: 48-byte header (magic "SUSPCKPT", format version, particle and pair counts,
// payload size, FNV-1a checksum of the payload), then the scene key and the tagged sections that
// engine/io/checkpoint_layout.hpp describes once for writing, reading and the configuration view.  Written to
// checkpoint.bin.tmp, flushed to disk, then the old checkpoint.bin becomes checkpoint.prev.bin
// and the new file is renamed into place, so a crash at any moment leaves one that loads.
#pragma once

#include "engine/io/configuration.hpp"
#include "engine/io/run_output.hpp"
#include "engine/io/scene.hpp"
#include "components/world.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace io {

// Version 2 added the per-stage warm starts of the iterative solves, version 3 the automatic
// solver's cost-model inputs, version 4 its latest limit (summary.json reports it); older files
// still load (their stage warm starts are empty, so the first solves start from the last total
// velocity; without the inputs the next pattern is analysed; the limit is 0 until the next solve);
// version 5 the contact stiffnesses in use and their feedback's window (older files hold the
// scene's fixed kn, kt: their scene key says auto_stiffness = "rate" when kn is "auto"); version 6
// the rate and what holds it (physics.md 8.7), and each sample's rate and eps_dot kappa (older
// files ran at the scene's one rate); version 7 the pattern of the latest symbolic analysis (older
// files: none, so the analyses count may exceed that of the run left alone by one); version 8 the
// incomplete-Cholesky preconditioner's matrix and age (older files: none, so the next solve
// computes it from the current matrix); version 9 the rolling and twisting springs (older files:
// none, and their scenes have no rolling resistance).
inline constexpr std::uint32_t checkpoint_format_version = 9;
inline constexpr std::uint32_t oldest_checkpoint_format_version = 1;

// The run loop's state between two steps.
struct LoopState {
    long output_index = 0;            // output times reached so far
    double next_snapshot = 0;         // strain of the next XYZ snapshot
    double next_checkpoint = 0;       // strain of the next periodic checkpoint
    double dt_since_output = 0;       // strain stepped since the last written sample
    long steps_since_output = 0;
    bool pending_sample = false;      // the next step's predictor computes an output stress
    double wall_seconds = 0;          // wall time of the run up to this state
    std::uint64_t series_bytes = 0;   // timeseries.tsv and snapshots.xyz sizes at this state
    std::uint64_t snapshot_bytes = 0;
    std::vector<Sample> samples;      // rows written so far (the averaging accumulators)
};

// The scene as the checkpoint records it: the resolved TOML with the keys that cannot change
// the trajectory (run folder, overwrite, thread count, checkpoint cadence) neutralised.
std::string checkpoint_scene_key(const Scene& scene);

std::string serialize_checkpoint(const components::World& world, const LoopState& loop, const std::string& scene_key);
// The same into `out`, reusing its capacity (the run loop serialises at every output time).
void serialize_checkpoint(const components::World& world, const LoopState& loop, const std::string& scene_key, std::string& out);

// Atomic write into dir/checkpoint.bin, keeping the previous one as checkpoint.prev.bin.
void write_checkpoint(const std::string& dir, const std::string& bytes);

bool has_checkpoint(const std::string& dir);

// Loads dir/checkpoint.bin, or checkpoint.prev.bin when the newest is missing or damaged.
// Throws model::Error naming the file and what is wrong (magic, version, sizes, checksum,
// truncation) when neither loads, and when the checkpoint was written for another scene
// (naming the first line that differs).  Returns the path it loaded.  `numerics_may_differ`:
// the [numerics] tables are left out of that comparison (a retuned resume: the state carries on
// under other numerical settings, so the run is no longer the one left alone).
std::string load_checkpoint(const std::string& dir, const std::string& scene_key, components::World& world, LoopState& loop,
                            bool numerics_may_differ = false);

// The scene key the newest loadable checkpoint in `dir` was written under, as stored; the same
// of a checkpoint's bytes (`source` names them in messages).
std::string checkpoint_scene_record(const std::string& dir);
std::string checkpoint_scene_record_of(const std::string& bytes, const std::string& source);

// The box and radii of the newest loadable checkpoint in `dir` as a configuration (positions
// are placeholders), so a resumed run builds its World without regenerating the packing.
Configuration checkpoint_configuration(const std::string& dir);
Configuration checkpoint_configuration_of(const std::string& bytes, const std::string& source);

// Parses one checkpoint file's bytes into world and loop (tests; `source` names it in errors).
void parse_checkpoint(const std::string& bytes, const std::string& source, const std::string& scene_key, components::World& world,
                      LoopState& loop, bool numerics_may_differ = false);

}  // namespace io
