// core.cpp: suspflow._core, the engine from Python (pybind11; docs/python.md).  A Simulation is
// one scene's World and step program; run() is the apps' run (the same run folder, bitwise the
// same outputs), step() advances the state without outputs, and the arrays are read-only numpy
// views of the engine's memory.  The GIL is released while the engine steps; Ctrl-C stops a run
// at the end of the step with a checkpoint, as SIGINT stops the apps.
#include "engine/io/checkpoint.hpp"
#include "engine/io/configuration.hpp"
#include "engine/model/error.hpp"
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

class Simulation {
public:
    // `text` is the scene's TOML, `source` names it in messages; `base` is the folder relative
    // paths in it are read from (a scene file's folder, or empty for text).
    Simulation(const std::string& text, const std::string& source, const std::string& path,
               const std::vector<std::string>& overrides)
    {
        io::Scene scene = path.empty() ? io::parse_scene_text(text, source, overrides)
                                       : io::parse_scene_file(path, overrides);
        if (const auto note = simulation::thicken_thin_generator_box(scene)) notes_.push_back(*note);
        simulation::check_scene_configuration(scene);
        sim_ = std::make_unique<simulation::Simulation>(std::move(scene));
    }

    const io::Scene& scene() const { return sim_->scene(); }
    components::World& world() { return sim_->world(); }

    // The apps' run: the scene's folder, its outputs, a checkpoint at Ctrl-C.  Returns the
    // run's status ("complete", "interrupted") and its kappa.
    py::dict run(double strain, bool resume, const std::function<void(double)>& progress, bool verbose)
    {
        if (stepped_) throw model::Error("run(): step() has moved this simulation; make a new Simulation to run the scene");
        io::Scene& scene = sim_->scene();   // until a resume rebuilds the simulation
        if (strain > 0 && strain != scene.strain) {   // as --strain would set it
            if (!scene.stages.empty()) throw model::Error("run(strain=...): a sequence lasts its stages' strains");
            if (scene.output.transient && *scene.output.transient >= strain)
                throw model::Error("run(strain=" + std::to_string(strain) + "): output.transient = " +
                                    std::to_string(*scene.output.transient) + " is out of range; expected 0 <= transient < strain");
            scene.strain = strain;
        } else if (!(strain >= 0) || std::isinf(strain)) {
            throw model::Error("run(strain=" + std::to_string(strain) + "): expected strain > 0");
        }
        const std::string summary = scene.output.dir + "/summary.json";
        py::dict out;
        if (resume && std::filesystem::exists(summary)) {
            out["status"] = "complete already";
            return out;
        }
        io::RunFolderLock lock(scene.output.dir);
        if (resume && io::has_checkpoint(scene.output.dir)) {   // the particles come from the checkpoint
            io::Scene kept = scene;
            sim_.reset();
            sim_ = std::make_unique<simulation::Simulation>(std::move(kept), simulation::Start::checkpoint);
        }
        const std::string dir = sim_->scene().output.dir;
        bool interrupted = false;
        simulation::RunOptions options;
        options.resume = resume;
        options.terminal_progress = verbose;
        options.stop_requested = [&] { return interrupted; };
        options.after_step = [&](const components::World& world) {
            py::gil_scoped_acquire gil;
            if (PyErr_CheckSignals() != 0) {   // Ctrl-C: finish this step, checkpoint, stop
                PyErr_Clear();
                interrupted = true;
            }
            if (progress && world.integrator.landed_on_stop) progress(world.clock.time);
        };
        std::ostringstream quiet;
        simulation::RunResult result;
        {
            py::gil_scoped_release released;
            result = sim_->run(verbose ? static_cast<std::ostream&>(std::cerr) : quiet, options);
        }
        ran_ = true;
        if (result.status == simulation::RunStatus::interrupted) {
            const std::string message = "interrupted at strain " + std::to_string(sim_->world().clock.time) +
                                        ": checkpoint written to " + dir +
                                        "/checkpoint.bin; run(resume=True) continues";
            PyErr_SetString(PyExc_KeyboardInterrupt, message.c_str());
            throw py::error_already_set();
        }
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
        if (ran_) throw model::Error("step(): run() has finished this simulation's run; make a new Simulation");
        py::gil_scoped_release released;
        auto& program = sim_->program();
        auto& world = sim_->world();
        if (!initialised_) {
            program.initialise(world);
            program.evaluate(world);
            initialised_ = true;
        }
        for (long k = 0; k < n; ++k) {
            world.integrator.next_stop = std::numeric_limits<double>::infinity();
            program.request_stress(true);
            program.step(world);
            simulation::check_state(world, sim_->scene());
        }
        stepped_ = true;
    }

    const std::vector<std::string>& notes() const { return notes_; }

private:
    std::unique_ptr<simulation::Simulation> sim_;
    std::vector<std::string> notes_;
    bool initialised_ = false, stepped_ = false, ran_ = false;
};

}  // namespace

PYBIND11_MODULE(_core, m)
{
    m.doc() = "suspflow's engine: Simulation(scene) runs, steps and shows a dense suspension (docs/python.md)";
    static py::exception<model::Error> scene_error(m, "EngineError", PyExc_ValueError);
    static py::exception<model::NumericalFailure> numerical(m, "NumericalFailure", PyExc_RuntimeError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const model::NumericalFailure& e) {
            PyErr_SetString(numerical.ptr(), e.what());
        } catch (const model::Error& e) {
            PyErr_SetString(scene_error.ptr(), e.what());
        }
    });

    py::class_<Simulation>(m, "Simulation")
        .def(py::init<const std::string&, const std::string&, const std::string&, const std::vector<std::string>&>(),
             py::arg("text"), py::arg("source"), py::arg("path"), py::arg("overrides"))
        .def("run", &Simulation::run, py::arg("strain") = 0.0, py::arg("resume") = false,
             py::arg("progress") = nullptr, py::arg("verbose") = false)
        .def("step", &Simulation::step, py::arg("n") = 1)
        .def_property_readonly("notes", &Simulation::notes)
        .def_property_readonly("run_folder", [](const Simulation& s) { return s.scene().output.dir; })
        .def_property_readonly("scene_toml", [](const Simulation& s) { return io::scene_to_toml(s.scene()); })
        .def_property_readonly("strain", [](Simulation& s) { return s.world().clock.time; })
        .def_property_readonly("steps", [](Simulation& s) { return s.world().clock.step; })
        .def_property_readonly("rate", [](Simulation& s) { return s.world().control.rate; })
        .def_property_readonly("positions", [](py::object self) { return rows_of(self.cast<Simulation&>().world().particles.position, self); })
        .def_property_readonly("radii", [](py::object self) {
            const auto& r = self.cast<Simulation&>().world().particles.radius;
            return view(r.data(), {r.size()}, {sizeof(double)}, self);
        })
        .def_property_readonly("velocities", [](py::object self) { return rows_of(self.cast<Simulation&>().world().particles.velocity_na, self); })
        .def_property_readonly("angular_velocities", [](py::object self) { return rows_of(self.cast<Simulation&>().world().particles.omega_na, self); })
        .def_property_readonly("cell", [](py::object self) {
            const auto& b = self.cast<Simulation&>().world().cell.basis;   // columns are the edge vectors
            return view(b.data(), {3, 3}, {sizeof(double), 3 * static_cast<py::ssize_t>(sizeof(double))}, self);
        })
        .def_property_readonly("pair_i", [](py::object self) { return vector_view(self.cast<Simulation&>().world().pairs.i, self); })
        .def_property_readonly("pair_j", [](py::object self) { return vector_view(self.cast<Simulation&>().world().pairs.j, self); })
        .def_property_readonly("pair_gap", [](py::object self) { return vector_view(self.cast<Simulation&>().world().pairs.gap, self); })
        .def_property_readonly("pair_contact", [](py::object self) { return vector_view(self.cast<Simulation&>().world().pairs.contact, self); })
        .def_property_readonly("pair_sliding", [](py::object self) { return vector_view(self.cast<Simulation&>().world().pairs.sliding, self); })
        .def_property_readonly("stress", [](Simulation& s) {
            // The total stress of the latest solve in eta0 eps_dot (a copy: it is a sum of parts).
            const Eigen::Matrix3d sigma = model::stress_in_eta0_epsdot(s.world().stress.total());
            py::array_t<double> a({3, 3});
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) a.mutable_at(r, c) = sigma(r, c);
            return a;
        })
        .def_property_readonly("stress_parts", [](py::object self) {
            // The engine's own stress of the latest solve, by origin, in F_H/a^2 (read-only views).
            auto& st = self.cast<Simulation&>().world().stress;
            const py::ssize_t d = sizeof(double);
            py::dict parts;
            parts["hydrodynamic"] = view(st.hydrodynamic.data(), {3, 3}, {d, 3 * d}, self);
            parts["contact"] = view(st.contact.data(), {3, 3}, {d, 3 * d}, self);
            parts["repulsive"] = view(st.repulsive.data(), {3, 3}, {d, 3 * d}, self);
            return parts;
        })
        .def_property_readonly("response", [](Simulation& s) {
            const auto& w = s.world();
            const auto f = model::response_functions(model::stress_in_eta0_epsdot(w.stress.total()), w.flow);
            py::dict d;
            d["kappa"] = f.kappa;
            d["lambda0"] = f.lambda0;
            d["lambda3"] = f.lambda3;
            d["pressure"] = f.pressure;
            d["angle"] = f.angle * 180.0 / model::pi;
            d["contacts"] = w.stress.contacts;
            return d;
        });
}
