// core.cpp: suspflow._core, the engine from Python (pybind11; docs/python.md).  A Simulation is
// one scene's World and step program, from the scene's particles or from arrays; run() is the
// apps' run (the same run folder, bitwise the same outputs), from t = 0, from a stepped state, or
// on from a complete run; step() advances the state without outputs; save() and load() keep and
// restore the whole state.  The arrays are read-only numpy views of the engine's memory.  The GIL
// is released while the engine steps; Ctrl-C stops a run at the end of the step with a
// checkpoint, as SIGINT stops the apps.
#include "engine/io/checkpoint.hpp"
#include "engine/io/configuration.hpp"
#include "engine/model/error.hpp"
#include "engine/model/number_text.hpp"
#include "engine/io/file_io.hpp"
#include "engine/simulation/extension.hpp"
#include "engine/simulation/particle_loads.hpp"
#include "engine/simulation/run.hpp"
#include "engine/io/run_configuration.hpp"
#include "engine/io/run_lock.hpp"
#include "engine/io/run_output.hpp"
#include "engine/io/scene_parser.hpp"
#include "engine/simulation/state_checks.hpp"
#include "engine/model/units.hpp"
#include "engine/simulation/simulation.hpp"
#include "engine/simulation/world_setup.hpp"

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include <unistd.h>

namespace py = pybind11;

namespace {

// A read-only array over engine memory that keeps `owner` (the Simulation) alive.
template <class T>
py::array view(const T* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides, py::handle owner)
{
    py::array a(py::dtype::of<T>(), std::move(shape), std::move(strides), data, owner);
    a.attr("setflags")(py::arg("write") = false);
    return a;
}

// A 3 x n column-major Eigen matrix as an (n, 3) array.
py::array rows_of(const Eigen::Matrix3Xd& m, py::handle owner)
{
    return view(m.data(), {m.cols(), 3}, {3 * static_cast<py::ssize_t>(sizeof(double)), sizeof(double)}, owner);
}

template <class T>
py::array vector_view(const std::vector<T>& v, py::handle owner)
{
    return view(v.data(), {static_cast<py::ssize_t>(v.size())}, {sizeof(T)}, owner);
}

// A configuration from arrays: positions (n, 3) and radii (n,) in a, box (lx, ly, lz) of the
// undeformed orthogonal cell; positions are taken into the box.  One line per refusal, naming
// the argument and the allowed range.
io::Configuration configuration_of_arrays(const py::array_t<double, py::array::c_style | py::array::forcecast>& positions,
                                          const py::array_t<double, py::array::c_style | py::array::forcecast>& radii,
                                          const std::vector<double>& box, double max_overlap)
{
    if (box.size() != 3 || !(box[0] > 0 && box[1] > 0 && box[2] > 0) || !std::isfinite(box[0] + box[1] + box[2]))
        throw model::Error("box: expected three edges (lx, ly, lz) with 0 < edge, in a");
    if (positions.ndim() != 2 || positions.shape(1) != 3)
        throw model::Error("positions: expected an array of shape (n, 3)");
    const py::ssize_t n = positions.shape(0);
    if (radii.ndim() != 1 || radii.shape(0) != n)
        throw model::Error("radii: expected an array of shape (" + std::to_string(n) + ",), one radius per position");
    if (n < 2) throw model::Error("positions: expected at least 2 particles");
    io::Configuration c;
    c.lx = box[0];
    c.ly = box[1];
    c.lz = box[2];
    c.position.resize(3, n);
    c.radius.resize(n);
    const auto x = positions.unchecked<2>();
    const auto r = radii.unchecked<1>();
    double smallest = std::numeric_limits<double>::infinity();
    for (py::ssize_t k = 0; k < n; ++k) {
        if (!(r(k) > 0) || !std::isfinite(r(k)))
            throw model::Error("radii[" + std::to_string(k) + "] = " + model::shortest_text(r(k)) + ": expected 0 < radius");
        smallest = std::min(smallest, r(k));
        c.radius(k) = r(k);
        for (int d = 0; d < 3; ++d) {
            if (!std::isfinite(x(k, d)))
                throw model::Error("positions[" + std::to_string(k) + "]: expected finite coordinates");
            const double edge = box[static_cast<std::size_t>(d)];
            const double wrapped = x(k, d) - edge * std::floor(x(k, d) / edge);
            c.position(d, k) = wrapped < edge ? wrapped : 0.0;
        }
    }
    if (std::abs(smallest - 1.0) > 1e-9)
        throw model::Error("radii: the smallest is " + model::shortest_text(smallest) +
                           "; expected 1 (the length unit a is the smaller radius)");
    const double overlap = io::max_surface_overlap(c);
    if (overlap > max_overlap)
        throw model::Error("positions: two surfaces overlap by " + model::shortest_text(overlap) +
                           " a; expected at most numerics.max_overlap = " + model::shortest_text(max_overlap));
    return c;
}

// Each particle's force (or torque) by origin, as (n, 3) arrays.
py::dict loads_by_origin(const components::World& world, bool torques)
{
    const auto loads = simulation::particle_loads(world);
    py::dict d;
    for (const auto& [name, m] : {std::pair<const char*, const simulation::Loads6*>{"contact", &loads.contact},
                                  {"repulsive", &loads.repulsive}, {"brownian", &loads.brownian},
                                  {"hydrodynamic", &loads.hydrodynamic}}) {
        const py::ssize_t n = m->cols();
        py::array_t<double> a({n, py::ssize_t{3}});
        auto v = a.mutable_unchecked<2>();
        for (py::ssize_t k = 0; k < n; ++k)
            for (int c = 0; c < 3; ++c) v(k, c) = (*m)(c + (torques ? 3 : 0), k);
        d[name] = a;
    }
    return d;
}

py::array_t<double> matrix3(const Eigen::Matrix3d& m)
{
    py::array_t<double> a({3, 3});
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a.mutable_at(r, c) = m(r, c);
    return a;
}

class Simulation {
public:
    // `text` is the scene's TOML, `source` names it in messages; `path` is a scene file to read
    // instead.  With `positions`, `radii` and `box` the particles come from them, not from the scene.
    Simulation(const std::string& text, const std::string& source, const std::string& path,
               const std::vector<std::string>& overrides, py::object positions, py::object radii, py::object box)
    {
        const auto parse = [&](const std::vector<std::string>& sets) {
            return path.empty() ? io::parse_scene_text(text, source, sets) : io::parse_scene_file(path, sets);
        };
        const bool arrays = !positions.is_none() || !radii.is_none() || !box.is_none();
        try {
            scene_ = parse(overrides);
        } catch (const model::Error& e) {   // arrays: the scene need not name particles
            if (!arrays || std::string(e.what()).find("missing required key particles.config") == std::string::npos) throw;
            std::vector<std::string> sets = overrides;
            sets.push_back("particles.config=\"<arrays>\"");
            scene_ = parse(sets);
        }
        if (arrays) {
            if (positions.is_none() || radii.is_none() || box.is_none())
                throw model::Error("positions, radii, box: give all three or none (the scene's particles)");
            start_ = configuration_of_arrays(positions, radii, box.cast<std::vector<double>>(), scene_.numerics.max_overlap);
            from_arrays_ = true;
        } else {
            if (const auto note = simulation::thicken_thin_generator_box(scene_)) notes_.push_back(*note);
            simulation::check_scene_configuration(scene_);
            start_ = simulation::starting_configuration(scene_, simulation::Start::scene);
        }
        build();
    }

    // A Simulation of a state that save() wrote: the scene it holds, with `overrides` (the keys a
    // checkpoint's scene key leaves free, and [numerics]), continuing bitwise as the saved one would have.
    static std::unique_ptr<Simulation> load(const std::string& path, const std::vector<std::string>& overrides)
    {
        std::string bytes;
        try {
            bytes = io::file_bytes(path);
        } catch (const model::Error&) {
            throw model::Error(path + ": cannot open for reading; expected a file that Simulation.save wrote");
        }
        const std::string key = io::checkpoint_scene_record_of(bytes, path);
        std::vector<std::string> sets = {"output.dir=\"runs/loaded\""};
        sets.insert(sets.end(), overrides.begin(), overrides.end());
        auto s = std::unique_ptr<Simulation>(new Simulation());
        s->scene_ = io::parse_scene_text(key, path + " (its scene)", sets);
        s->start_ = io::checkpoint_configuration_of(bytes, path);
        s->from_arrays_ = true;
        s->build();
        io::LoopState loop;
        io::parse_checkpoint(bytes, path, io::checkpoint_scene_key(s->scene_), s->world(), loop, true);
        s->sim_->program().restore(s->world());
        s->evaluated_ = s->moved_ = true;
        return s;
    }

    const io::Scene& scene() const { return sim_->scene(); }
    components::World& world() { return sim_->world(); }

    // The state is evaluated (pairs, forces, stress) before it is first read or stepped.
    components::World& ready()
    {
        if (!evaluated_) {
            py::gil_scoped_release released;
            sim_->program().initialise(world());
            sim_->program().evaluate(world());
            evaluated_ = true;
        }
        return world();
    }

    void set_positions(const py::array_t<double, py::array::c_style | py::array::forcecast>& positions)
    {
        if (moved_ || ran_) throw model::Error("positions: set them before the first step or run; this simulation has moved");
        const py::array_t<double> radii(start_.radius.size(), start_.radius.data());   // a copy of the radii
        io::Configuration c = configuration_of_arrays(positions, radii, {start_.lx, start_.ly, start_.lz}, scene_.numerics.max_overlap);
        start_ = std::move(c);
        from_arrays_ = true;
        build();
    }

    // The apps' run into the scene's folder, to `strain` (absolute) when given.  From t = 0 it is
    // the app's run bitwise; after step() it runs from the state reached; after a complete run a
    // longer strain continues it (extension.hpp).  Returns status, kappa and its error, steps.
    py::dict run(py::object self, double strain, bool resume, const std::function<void(double)>& progress, bool verbose,
                 const py::object& callback, long every)
    {
        if (!moved_ && !resume && evaluated_ && !ran_) build();   // read at t = 0 only: start afresh, as the app does
        io::Scene& scene = sim_->scene();
        const double before = scene.strain;
        if (!(strain >= 0) || std::isinf(strain))
            throw model::Error("run(strain=" + model::shortest_text(strain) + "): expected strain > 0");
        if (strain > 0 && strain != scene.strain) {   // as --strain would set it
            if (!scene.stages.empty()) throw model::Error("run(strain=...): a sequence lasts its stages' strains");
            scene.strain = strain;
        }
        if (every < 0) throw model::Error("run(every=" + std::to_string(every) + "): expected every >= 0 (0: at each output)");
        const bool extend = ran_ && !moved_;   // this object's run is complete: a longer strain goes on
        if (extend) resume = true;
        if (moved_ && resume)
            throw model::Error("run(resume=True): this simulation has been stepped; resume continues a run folder from a new Simulation");
        const bool from_state = moved_;
        if (scene.output.transient && *scene.output.transient >= scene.strain && !extend)
            throw model::Error("run(strain=" + model::shortest_text(scene.strain) + "): output.transient = " +
                               model::shortest_text(*scene.output.transient) + " is out of range; expected 0 <= transient < strain");
        if (from_state && !(scene.strain > world().clock.time))
            throw model::Error("run(strain=" + model::shortest_text(scene.strain) + "): the state is at strain " +
                               model::shortest_text(world().clock.time) + "; expected a longer strain");

        const std::string dir = scene.output.dir;
        const std::string summary = dir + "/summary.json";
        py::dict out;
        std::optional<simulation::Continuation> longer;
        if (resume) {
            longer = simulation::continuation(scene);
            if (!longer && std::filesystem::exists(summary)) {
                scene.strain = before;
                out["status"] = "complete already";
                return out;
            }
        }
        io::RunFolderLock lock(dir);
        if (resume && io::has_checkpoint(dir)) {   // the particles come from the checkpoint
            io::Scene kept = scene;
            sim_.reset();
            sim_ = std::make_unique<simulation::Simulation>(std::move(kept), simulation::Start::checkpoint);
        }
        std::filesystem::path written;   // arrays: their configuration, which the run folder keeps
        if (from_arrays_ && !resume && !from_state) {
            written = std::filesystem::temp_directory_path() / ("suspflow_arrays_" + std::to_string(::getpid()) + ".txt");
            io::write_configuration(written.string(), start_);
            sim_->scene().particles.generator.reset();
            sim_->scene().particles.config = written.string();
        }
        std::string start_state;   // a run from a stepped state keeps that state as start.bin
        if (from_state) io::serialize_checkpoint(world(), io::LoopState{}, io::checkpoint_scene_key(sim_->scene()), start_state);

        bool interrupted = false;
        long steps = 0;
        simulation::RunOptions options;
        options.resume = resume;
        options.from_state = from_state;
        if (longer) options.resume_key = longer->checkpoint_key;
        options.terminal_progress = verbose;
        options.stop_requested = [&] { return interrupted; };
        options.after_step = [&](const components::World& w) {
            py::gil_scoped_acquire gil;
            if (PyErr_CheckSignals() != 0) {   // Ctrl-C: finish this step, checkpoint, stop
                PyErr_Clear();
                interrupted = true;
            }
            ++steps;
            if (progress && w.integrator.landed_on_stop) progress(w.clock.time);
            if (!callback.is_none() && (every > 0 ? steps % every == 0 : w.integrator.landed_on_stop)) callback(self);
        };
        std::ostringstream quiet;
        simulation::RunResult result;
        try {
            py::gil_scoped_release released;
            result = sim_->run(verbose ? static_cast<std::ostream&>(std::cerr) : quiet, options);
        } catch (...) {
            if (!written.empty()) std::filesystem::remove(written);
            throw;
        }
        if (!written.empty()) std::filesystem::remove(written);
        if (!start_state.empty()) io::write_file_atomically(dir + "/start.bin", start_state);
        evaluated_ = true;
        moved_ = false;
        if (result.status == simulation::RunStatus::interrupted) {
            const std::string message = "interrupted at strain " + model::shortest_text(world().clock.time) +
                                        ": checkpoint written to " + dir + "/checkpoint.bin; run(resume=True) continues";
            PyErr_SetString(PyExc_KeyboardInterrupt, message.c_str());
            throw py::error_already_set();
        }
        ran_ = true;
        out["status"] = "complete";
        out["kappa"] = result.kappa_mean;
        out["kappa_sem"] = result.kappa_sem;
        out["steps"] = result.steps;
        out["wall_seconds"] = result.wall_seconds;
        return out;
    }

    // n steps of the scene's integrator, no outputs.
    void step(long n)
    {
        if (n < 0) throw model::Error("step(n=" + std::to_string(n) + "): expected n >= 0");
        ready();
        py::gil_scoped_release released;
        auto& program = sim_->program();
        auto& w = world();
        for (long k = 0; k < n; ++k) {
            w.integrator.next_stop = std::numeric_limits<double>::infinity();
            program.request_stress(true);
            program.step(w);
            simulation::check_state(w, sim_->scene());
        }
        moved_ = true;
        ran_ = false;
    }

    // The state as save() keeps it, to `path`, written atomically.
    void save(const std::string& path)
    {
        const components::World& w = ready();
        io::write_file_atomically(path, io::serialize_checkpoint(w, io::LoopState{}, io::checkpoint_scene_key(sim_->scene())));
    }

    const std::vector<std::string>& notes() const { return notes_; }

private:
    Simulation() = default;

    void build()
    {
        sim_.reset();
        sim_ = std::make_unique<simulation::Simulation>(scene_, start_);
        evaluated_ = moved_ = ran_ = false;
    }

    io::Scene scene_;               // as given (a resume or a run may change the simulation's copy)
    io::Configuration start_;       // the particles at t = 0
    bool from_arrays_ = false;      // start_ is not the scene's own configuration
    std::unique_ptr<simulation::Simulation> sim_;
    std::vector<std::string> notes_;
    bool evaluated_ = false;        // the state has been initialised and solved
    bool moved_ = false;            // step() has moved it since the build or the last run
    bool ran_ = false;              // a run is complete and nothing has moved since
};

}  // namespace

PYBIND11_MODULE(_core, m)
{
    m.doc() = "suspflow's engine: Simulation(scene) runs, steps and shows a dense suspension (docs/python.md)";
    static py::exception<model::Error> scene_error(m, "EngineError", PyExc_ValueError);
    static py::exception<model::NumericalFailure> numerical(m, "NumericalFailure", PyExc_RuntimeError);
    scene_error.attr("__doc__") = "The engine refuses a scene, override, configuration or argument: one line naming it "
                                  "and the allowed range (suspflow.SceneError rewraps it).";
    numerical.attr("__doc__") = "A run went bad (a non-finite state, an overlap beyond numerics.max_overlap, a failed "
                                "factorisation); its last good state is checkpointed in the run folder.";
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const model::NumericalFailure& e) {
            PyErr_SetString(numerical.ptr(), e.what());
        } catch (const model::Error& e) {
            PyErr_SetString(scene_error.ptr(), e.what());
        }
    });

    py::class_<Simulation>(m, "Simulation", "One scene's World and step program (suspflow.Simulation wraps it).")
        .def(py::init<const std::string&, const std::string&, const std::string&, const std::vector<std::string>&, py::object,
                      py::object, py::object>(),
             py::arg("text"), py::arg("source"), py::arg("path"), py::arg("overrides"), py::arg("positions") = py::none(),
             py::arg("radii") = py::none(), py::arg("box") = py::none())
        .def(py::init([](const std::string& saved, const std::vector<std::string>& overrides) { return Simulation::load(saved, overrides); }),
             py::arg("saved"), py::arg("overrides"))
        .def("run",
             [](py::object self, double strain, bool resume, const std::function<void(double)>& progress, bool verbose,
                py::object callback, long every) {
                 return self.cast<Simulation&>().run(self, strain, resume, progress, verbose, callback, every);
             },
             py::arg("strain") = 0.0, py::arg("resume") = false, py::arg("progress") = nullptr, py::arg("verbose") = false,
             py::arg("callback") = py::none(), py::arg("every") = 0,
             "The scene's run into its run folder (suspflow.Simulation.run documents it).")
        .def("step", &Simulation::step, py::arg("n") = 1, "n steps of the scene's integrator, no outputs.")
        .def("save", &Simulation::save, py::arg("path"), "The whole state to path, atomically (Simulation.load reads it).")
        .def_property_readonly("notes", &Simulation::notes,
            "The engine's notes on the scene (a thin generated box thickened), one line each.")
        .def_property_readonly("run_folder", [](const Simulation& s) { return s.scene().output.dir; },
            "The run folder (output.dir) that run() writes.")
        .def_property_readonly("scene_toml", [](const Simulation& s) { return io::scene_to_toml(s.scene()); },
            "The resolved scene as TOML: every key, defaults included.")
        .def_property_readonly("strain", [](Simulation& s) { return s.world().clock.time; },
            "The strain of the state (2 eps_dot t in extension, gamma_dot t in shear).")
        .def_property_readonly("steps", [](Simulation& s) { return s.world().clock.step; },
            "Time steps taken since t = 0.")
        .def_property_readonly("rate", [](Simulation& s) { return s.world().flow.eps_dot > 0 ? s.world().control.rate : 0.0; },
            "The rate of the state, eps_dot / eps_dot0 (it follows the stress under stress control); with "
            "Brownian forces the Peclet number, 0 at rest.")
        .def_property("positions",
                      [](py::object self) { return rows_of(self.cast<Simulation&>().world().particles.position, self); },
                      [](Simulation& s, const py::array_t<double, py::array::c_style | py::array::forcecast>& x) { s.set_positions(x); },
            "Particle centres (n, 3) in a, lab frame: a read-only view; set before the first step or run to start from them.")
        .def_property_readonly("radii", [](py::object self) {
            const auto& r = self.cast<Simulation&>().world().particles.radius;
            return view(r.data(), {r.size()}, {sizeof(double)}, self);
        },
            "Radii (n,) in a: a read-only view of the engine's memory.")
        .def_property_readonly("velocities", [](py::object self) { return rows_of(self.cast<Simulation&>().ready().particles.velocity_na, self); },
            "Non-affine translational velocities Delta U (n, 3) of the latest solve, in a eps_dot0: a read-only view.")
        .def_property_readonly("angular_velocities", [](py::object self) { return rows_of(self.cast<Simulation&>().ready().particles.omega_na, self); },
            "Non-affine angular velocities Delta Omega (n, 3) of the latest solve: a read-only view.")
        .def_property_readonly("cell", [](py::object self) {
            const auto& b = self.cast<Simulation&>().world().cell.basis;   // columns are the edge vectors
            return view(b.data(), {3, 3}, {sizeof(double), 3 * static_cast<py::ssize_t>(sizeof(double))}, self);
        },
            "The cell's edge vectors as the columns of a (3, 3) array, in a: a read-only view.")
        .def_property_readonly("pair_i", [](py::object self) { return vector_view(self.cast<Simulation&>().ready().pairs.i, self); },
            "First particle of each pair of the current pair list (read again after a step).")
        .def_property_readonly("pair_j", [](py::object self) { return vector_view(self.cast<Simulation&>().ready().pairs.j, self); },
            "Second particle of each pair of the current pair list.")
        .def_property_readonly("pair_gap", [](py::object self) { return vector_view(self.cast<Simulation&>().ready().pairs.gap, self); },
            "Reduced gap h = r / abar - 2 of each pair.")
        .def_property_readonly("pair_contact", [](py::object self) { return vector_view(self.cast<Simulation&>().ready().pairs.contact, self); },
            "1 where a pair is in contact (h <= 0).")
        .def_property_readonly("pair_sliding", [](py::object self) { return vector_view(self.cast<Simulation&>().ready().pairs.sliding, self); },
            "1 where a contact slides at the Coulomb limit.")
        .def_property_readonly("stress", [](Simulation& s) { return matrix3(model::stress_in_eta0_epsdot(s.ready().stress.total())); },
            "Total stress (3, 3) of the latest solve in eta0 eps_dot (stress[0, 1] is kappa in simple shear); a copy.")
        .def_property_readonly("stress_parts", [](Simulation& s) {
            const auto& st = s.ready().stress;
            py::dict parts;
            parts["hydrodynamic"] = matrix3(model::stress_in_eta0_epsdot(st.hydrodynamic));
            parts["contact"] = matrix3(model::stress_in_eta0_epsdot(st.contact));
            parts["repulsive"] = matrix3(model::stress_in_eta0_epsdot(st.repulsive));
            if (st.has_brownian) parts["brownian"] = matrix3(model::stress_in_eta0_epsdot(st.brownian));
            return parts;
        },
            "The stress by origin (hydrodynamic, contact, repulsive, and brownian with thermal forces), each (3, 3) in eta0 eps_dot; they add up to stress.")
        .def_property_readonly("forces", [](Simulation& s) { return loads_by_origin(s.ready(), false); },
            "Each particle's force by origin (contact, repulsive, brownian, hydrodynamic), each (n, 3) in F_H, of the latest solve (docs/python.md).")
        .def_property_readonly("torques", [](Simulation& s) { return loads_by_origin(s.ready(), true); },
            "Each particle's torque by origin, as forces, in F_H a.")
        .def_property_readonly("response", [](Simulation& s) {
            const auto& w = s.ready();
            const auto f = model::response_functions(model::stress_in_eta0_epsdot(w.stress.total()), w.flow);
            py::dict d;
            d["kappa"] = f.kappa;
            d["lambda0"] = f.lambda0;
            d["lambda3"] = f.lambda3;
            d["pressure"] = f.pressure;
            d["angle"] = f.angle * 180.0 / model::pi;
            d["contacts"] = w.stress.contacts;
            return d;
        },
            "kappa, lambda0, lambda3 (eta0), pressure (eta0 eps_dot), angle (degrees) and the contact count of the latest solve.");
}
