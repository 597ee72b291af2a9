#include "engine/run.hpp"

#include "engine/run_output.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <ostream>

namespace engine {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0)
{
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

class Progress {
public:
    Progress(std::ostream& log, double total) : log_(log), total_(total), tty_(isatty(STDERR_FILENO)), t0_(Clock::now()) {}

    void update(double strain, bool last = false)
    {
        const double now = seconds_since(t0_);
        if (!last && now - last_print_ < (tty_ ? 0.5 : 30.0)) return;
        last_print_ = now;
        const double speed = strain / std::max(now, 1e-9);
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
    double total_;
    bool tty_;
    Clock::time_point t0_;
    double last_print_ = -1e9;
};

}  // namespace

RunResult run(const Scene& scene, World& world, StepProgram& program, std::ostream& log)
{
    const auto t0 = Clock::now();
    RunOutput out(scene, scene.output.dir);
    const double total = scene.strain;
    const double interval = scene.output.interval;
    const double snap_interval = scene.output.snapshot_interval;
    const double transient = scene.output.transient ? *scene.output.transient : 0.5 * total;

    const bool observe = scene.output.microstructure;
    auto in_window = [&] { return world.clock.time >= transient - 1e-12; };
    program.initialise(world);
    program.evaluate(world);
    program.observe(world, observe && in_window());
    out.write_sample(make_sample(world, scene, 0.0));
    out.write_snapshot(world);

    long output_index = 0;
    double next_snapshot = snap_interval;
    double dt_since_output = 0;
    long steps_since_output = 0;
    Progress progress(log, total);
    bool pending_sample = false;
    while (world.clock.time < total - 1e-12) {
        const double next_output = std::min(total, (output_index + 1) * interval);
        world.integrator.next_stop = next_output;
        program.request_stress(pending_sample);
        program.step(world);
        if (pending_sample) {
            // The stress of the output state was computed by this step's predictor solve.
            Sample s = make_sample(world, scene, dt_since_output / std::max<long>(steps_since_output, 1));
            s.strain = (output_index)*interval;
            out.write_sample(s);
            pending_sample = false;
            dt_since_output = 0;
            steps_since_output = 0;
        }
        dt_since_output += world.clock.dt;
        ++steps_since_output;
        if (world.integrator.landed_on_stop && world.clock.time < total - 1e-12) {
            ++output_index;
            pending_sample = true;
            program.observe(world, observe && in_window());
            if (snap_interval > 0 && world.clock.time >= next_snapshot - 1e-12) {
                out.write_snapshot(world);
                next_snapshot += snap_interval;
            }
        }
        progress.update(world.clock.time);
    }
    // Final state: one more solve at t = total.
    program.evaluate(world);
    program.observe(world, observe);
    out.write_sample(make_sample(world, scene, dt_since_output / std::max<long>(steps_since_output, 1)));
    if (snap_interval > 0) out.write_snapshot(world);
    progress.update(world.clock.time, true);

    RunResult r;
    r.steps = world.clock.step;
    r.wall_seconds = seconds_since(t0);
    out.write_summary(transient, r.steps, r.wall_seconds, world);
    if (observe) out.write_microstructure(world);
    std::vector<double> kappas;
    for (const auto& s : out.samples()) {
        if (s.strain >= transient - 1e-12) kappas.push_back(s.total.kappa);
        r.max_overlap = std::max(r.max_overlap, s.max_overlap);
    }
    const auto k = block_average(kappas);
    r.kappa_mean = k.mean;
    r.kappa_sem = k.sem;
    return r;
}

}  // namespace engine
