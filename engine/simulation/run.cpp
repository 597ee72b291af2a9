#include "engine/simulation/run.hpp"

#include "engine/io/checkpoint.hpp"
#include "engine/model/error.hpp"
#include "engine/model/number_text.hpp"
#include "engine/runtime/interrupt.hpp"
#include "engine/io/run_output.hpp"
#include "engine/simulation/state_checks.hpp"
#include "engine/model/stiffness.hpp"
#include "engine/model/units.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <ostream>

namespace simulation {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0)
{
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

class Progress {
public:
    Progress(std::ostream& log, double total, double start, bool terminal)
        : log_(log), total_(total), start_(start), tty_(terminal && isatty(STDERR_FILENO)), t0_(Clock::now())
    {
    }

    void update(double strain, bool last = false)
    {
        const double now = seconds_since(t0_);
        if (!last && now - last_print_ < (tty_ ? 0.5 : 30.0)) return;
        last_print_ = now;
        const double speed = (strain - start_) / std::max(now, 1e-9);
        const double left = speed > 0 ? (total_ - strain) / speed : 0.0;
        char line[200];
        std::snprintf(line, sizeof line, "strain %.4g / %.4g (%3.0f%%)  %.3g strain/s  %.0f s left", strain, total_,
                      100.0 * strain / total_, speed, left);
        if (tty_) {
            std::fprintf(stderr, "\r%s   %s", line, last ? "\n" : "");
            std::fflush(stderr);
        } else {
            log_ << line << '\n' << std::flush;
        }
    }

private:
    std::ostream& log_;
    double total_, start_;   // strain at the end and where this process started
    bool tty_;
    Clock::time_point t0_;
    double last_print_ = -1e9;
};

}  // namespace

namespace {

void remove_checkpoints(const std::string& dir)
{
    std::error_code ec;
    for (const char* name : {"/checkpoint.bin", "/checkpoint.prev.bin", "/checkpoint.bin.tmp"})
        std::filesystem::remove(dir + name, ec);
}

void remove_previous_checkpoints(const std::string& dir)
{
    std::error_code ec;
    for (const char* name : {"/checkpoint.prev.bin", "/checkpoint.bin.tmp"}) std::filesystem::remove(dir + name, ec);
}

}  // namespace

namespace {

// The output index at which each stage ends (stage strains are whole output intervals).
std::vector<long> stage_end_outputs(const std::vector<io::Stage>& stages, double interval)
{
    std::vector<long> ends;
    double strain = 0;
    for (const io::Stage& st : stages) {
        strain += st.strain;
        ends.push_back(std::lround(strain / interval));
    }
    return ends;
}

// Each stage's span and averaging window, for summary.json.
std::vector<io::StageWindow> stage_windows(const std::vector<io::Stage>& stages)
{
    std::vector<io::StageWindow> out;
    double start = 0;
    for (const io::Stage& st : stages) {
        const double end = start + st.strain;
        out.push_back({st, start, end, start + (st.transient ? *st.transient : 0.5 * st.strain)});
        start = end;
    }
    return out;
}

void hold(components::World& world, const io::Stage& stage)
{
    if (stage.control == model::Control::stress) {
        world.control.stress_target = stage.value;
    } else {
        world.control.stress_target = 0;
        world.control.rate = model::unit_rate(stage.value);   // rest keeps the units of Pe = 1
    }
}

}  // namespace

RunResult run(const io::Scene& scene, components::World& world, runtime::StepProgram& program, std::ostream& log, const RunOptions& options)
{
    const auto t0 = Clock::now();
    const std::string& dir = scene.output.dir;
    const double total = scene.strain;
    const double interval = scene.output.interval;
    const double snap_interval = scene.output.snapshot_interval;
    const double checkpoint_interval = scene.output.checkpoint_interval;
    const double transient = scene.output.transient ? *scene.output.transient : 0.5 * total;
    const std::string scene_key = io::checkpoint_scene_key(scene);
    const model::StiffnessFeedback feedback = io::stiffness_feedback(scene);
    const auto stop_requested = options.stop_requested ? options.stop_requested : [] { return runtime::interrupt_requested(); };
    const std::vector<io::Stage> stages = io::run_stages(scene);
    const std::vector<long> stage_ends = stage_end_outputs(stages, interval);

    for (const std::string& line : program.warnings()) log << line << '\n';
    RunResult result;
    io::LoopState loop;
    const bool resumed = options.resume && io::has_checkpoint(dir);
    if (resumed) {
        const std::string path =
            io::load_checkpoint(dir, options.resume_key.empty() ? scene_key : options.resume_key, world, loop, options.retune);
        if (world.clock.time > total + 1e-12)
            throw model::Error("run.strain = " + model::shortest_text(total) + ": " + path + " is at strain " +
                               model::shortest_text(world.clock.time) + " already; expected strain >= " +
                               model::shortest_text(world.clock.time));
        program.restore(world);
        result.resumed_from = world.clock.time;
        log << "resuming from " << path << " at strain " << world.clock.time << ", step " << world.clock.step
            << (options.retune ? " under the scene's numerics" : "") << '\n';
    } else {
        remove_checkpoints(dir);
    }
    io::RunOutput out(scene, dir, resumed ? &loop.samples : nullptr, loop.series_bytes, loop.snapshot_bytes);
    loop.samples.clear();   // the output keeps them from here on

    const bool observe = scene.output.microstructure;
    auto in_window = [&] { return world.clock.time >= transient - 1e-12; };
    if (!resumed) {
        // A run from a state already stepped (Python's step(), then run()) keeps it: its first
        // row is a solve at that state, and the outputs follow on the strain grid from there.
        if (!options.from_state) program.initialise(world);
        program.evaluate(world);
        program.observe(world, observe && in_window());
        out.write_sample(io::make_sample(world, scene, 0.0));
        out.write_snapshot(world);
        const double t = world.clock.time;
        const auto after = [t](double every) { return every > 0 ? (std::floor(t / every + 1e-9) + 1) * every : every; };
        loop.output_index = static_cast<long>(std::floor(t / interval + 1e-9));
        loop.next_snapshot = after(snap_interval);
        loop.next_checkpoint = after(checkpoint_interval);
    }
    const double wall_before = loop.wall_seconds;
    auto snapshot_of_state = [&](std::string& bytes) {
        loop.wall_seconds = wall_before + seconds_since(t0);
        loop.series_bytes = out.series_bytes();
        loop.snapshot_bytes = out.snapshot_bytes();
        loop.samples = out.samples();
        io::serialize_checkpoint(world, loop, scene_key, bytes);
        loop.samples.clear();
    };
    std::string last_good;   // the state at the latest output time, written when a fault stops the run
    snapshot_of_state(last_good);

    // The row of the output state whose stress the latest solve computed; the stiffness feedback
    // takes its overlap and stretch.
    auto write_output_row = [&] {
        io::Sample s = io::make_sample(world, scene, loop.dt_since_output / std::max<long>(loop.steps_since_output, 1));
        s.strain = loop.output_index * interval;
        out.write_sample(s);
        if (feedback.take(world.stiffness, s.strain, s.max_overlap, s.max_stretch)) program.stiffness_changed(world);
        loop.pending_sample = false;
        loop.dt_since_output = 0;
        loop.steps_since_output = 0;
    };
    // A step landed on the next output time: the row's stress comes with the next step, a stage
    // may end, a snapshot or checkpoint may be due.
    auto reached_output_time = [&] {
        ++loop.output_index;
        loop.pending_sample = true;
        program.observe(world, observe && in_window());
        const auto ended = std::find(stage_ends.begin(), stage_ends.end() - 1, loop.output_index);
        if (ended != stage_ends.end() - 1) {
            // A stage ends here: its last row is this state under its own control, as at
            // the end of a run; then the next stage takes over.
            program.evaluate(world);
            check_state(world, scene);
            write_output_row();
            hold(world, stages[static_cast<std::size_t>(ended - stage_ends.begin()) + 1]);
            program.control_changed(world);
        }
        if (snap_interval > 0 && world.clock.time >= loop.next_snapshot - 1e-12) {
            out.write_snapshot(world);
            loop.next_snapshot += snap_interval;
        }
        const bool checkpoint_due = checkpoint_interval > 0 && world.clock.time >= loop.next_checkpoint - 1e-12;
        if (checkpoint_due) loop.next_checkpoint += checkpoint_interval;
        snapshot_of_state(last_good);
        if (checkpoint_due) io::write_checkpoint(dir, last_good);
    };
    // A complete run's end state (an extension's start) that landed on its output time has not
    // done that time's bookkeeping; one that ended a round-off short of it takes the step there.
    if (resumed && world.integrator.landed_on_stop && world.clock.time < total - 1e-12 &&
        world.clock.time > static_cast<double>(loop.output_index) * interval + 1e-12)
        reached_output_time();
    Progress progress(log, total, world.clock.time, options.terminal_progress);
    std::string end_state;
    try {
        while (world.clock.time < total - 1e-12) {
            if (stop_requested()) {
                snapshot_of_state(last_good);
                io::write_checkpoint(dir, last_good);
                if (observe) out.write_microstructure(world);
                log << "\ninterrupted at strain " << world.clock.time << ", step " << world.clock.step
                    << ": checkpoint written to " << dir << "/checkpoint.bin; continue with --resume\n";
                result.status = RunStatus::interrupted;
                result.steps = world.clock.step;
                result.wall_seconds = wall_before + seconds_since(t0);
                return result;
            }
            world.integrator.next_stop = std::min(total, (loop.output_index + 1) * interval);
            program.request_stress(loop.pending_sample);
            program.step(world);
            if (options.after_step) options.after_step(world);
            check_state(world, scene);
            // The stress of the output state was computed by this step's predictor solve.
            if (loop.pending_sample) write_output_row();
            loop.dt_since_output += world.clock.dt;
            ++loop.steps_since_output;
            if (world.integrator.landed_on_stop && world.clock.time < total - 1e-12) reached_output_time();
            progress.update(world.clock.time);
        }
        // The state a longer run holds here, before its bookkeeping of this output time: kept as
        // the complete run's checkpoint, from which a resume to a longer strain continues.
        snapshot_of_state(end_state);
        // Final state: one more solve at t = total.
        program.evaluate(world);
        check_state(world, scene);
    } catch (const model::NumericalFailure& e) {
        io::write_checkpoint(dir, last_good);
        if (observe) out.write_microstructure(world);
        throw model::NumericalFailure(std::string(e.what()) + "; the last good state (the latest output time) is in " + dir +
                               "/checkpoint.bin");
    }
    program.observe(world, observe);
    out.write_sample(io::make_sample(world, scene, loop.dt_since_output / std::max<long>(loop.steps_since_output, 1)));
    if (snap_interval > 0) out.write_snapshot(world);
    progress.update(world.clock.time, true);

    result.steps = world.clock.step;
    result.wall_seconds = wall_before + seconds_since(t0);
    // Completion is the last write: every other output and the end state (checkpoint.bin) first,
    // then summary.json, and only then is the previous checkpoint removed.  A failure before it
    // leaves a checkpoint and no summary, so --resume finishes the run.
    if (observe) out.write_microstructure(world);
    io::write_checkpoint(dir, end_state);
    out.write_summary(transient, result.steps, result.wall_seconds, world,
                      scene.stages.empty() ? std::vector<io::StageWindow>{} : stage_windows(stages));
    remove_previous_checkpoints(dir);
    std::vector<double> kappas;
    for (const auto& s : out.samples()) {
        if (s.strain >= transient - 1e-12) kappas.push_back(s.total.kappa);
        result.max_overlap = std::max(result.max_overlap, s.max_overlap);
    }
    const auto k = io::block_average(kappas);
    result.kappa_mean = k.mean;
    result.kappa_sem = k.sem;
    return result;
}

}  // namespace simulation
