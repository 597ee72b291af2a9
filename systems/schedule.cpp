#include "systems/schedule.hpp"

#include "engine/runtime/pipeline.hpp"
#include "engine/model/stiffness.hpp"
#include "systems/brownian_force.hpp"
#include "systems/brownian_stress.hpp"
#include "systems/contacts.hpp"
#include "systems/deform.hpp"
#include "systems/integrate.hpp"
#include "systems/lubrication.hpp"
#include "systems/microstructure.hpp"
#include "systems/neighbours.hpp"
#include "systems/pair_update.hpp"
#include "systems/rate_control.hpp"
#include "systems/repulsion.hpp"
#include "systems/rolling_resistance.hpp"
#include "systems/rolling_update.hpp"
#include "systems/solve.hpp"
#include "systems/stick_slip.hpp"
#include "systems/stress.hpp"

#include <cstdio>
#include <utility>
#include <vector>

namespace systems {

namespace {

using runtime::Pipeline;
using NodeId = Pipeline::NodeId;

class Program final : public runtime::StepProgram {
public:
    Program(const ScheduleOptions& o, components::World& world, bool serial) : world_(world)
    {
        lubrication_choice_ = o.lubrication;
        world.stiffness = o.initial_stiffness;
        law_.contacts = o.contacts;
        law_.friction = o.contacts &&
                        (o.mu_static > 0 || o.friction_law == model::FrictionLaw::critical_load_infinite_mu ||
                         o.friction_law == model::FrictionLaw::bounded);
        law_.mu_static = o.mu_static;
        law_.mu_dynamic = o.mu_dynamic;
        law_.friction_law = o.friction_law;
        const bool critical = model::is_critical_load(o.friction_law);
        law_.critical_load = critical ? o.critical_load : 0.0;
        law_.tangential_bound = o.friction_law == model::FrictionLaw::bounded ? o.max_tangential_force : 0.0;
        law_.cohesion = o.cohesion;
        law_.rolling.mu_rolling = o.contacts ? o.mu_rolling : 0.0;
        law_.rolling.mu_twisting = o.contacts ? o.mu_twisting : 0.0;
        kr_ = o.kr;
        kw_ = o.kw;
        with_rolling_ = law_.rolling.any();
        world.rolling = components::Rolling{};
        world.rolling.enabled = with_rolling_;

        neighbours_.skin = o.skin;
        neighbours_.lub_max_gap = o.lubrication.h_max;
        const bool euler = o.integrator == model::Integrator::euler;
        implicit_ = o.contacts && o.contact_integrator == model::ContactIntegrator::implicit_springs;
        stick_slip_iterations_ = implicit_ && law_.friction ? o.stick_slip_iterations : 0;
        // The iteration decides sticking within the step; without it a reversed slip re-sticks after it.
        law_.restick_on_reversal = implicit_ && stick_slip_iterations_ == 0;
        contacts_.implicit_springs = implicit_;
        corrector_contacts_.implicit_springs = implicit_;
        corrector_contacts_.corrector = true;
        rolling_resistance_.implicit_springs = corrector_rolling_resistance_.implicit_springs = implicit_;
        corrector_rolling_resistance_.corrector = true;
        take_stiffness(world.stiffness);
        repulsion_.law.length = o.repulsion_length;
        repulsion_.law.prefactor = o.repulsion_prefactor;
        repulsion_.strength = o.repulsion_strength;
        with_repulsion_ = o.repulsion;
        with_contacts_ = o.contacts;

        SolveOptions so;
        so.drag = o.drag;
        // With squeeze-only lubrication and no friction no torque couples to anything.
        so.rotations = !o.elide || o.lubrication.model == model::LubricationModel::tangential || law_.friction ||
                       with_rolling_;
        so.ordering = o.ordering;
        so.solver = o.solver;
        so.tolerance = o.solver_tolerance;
        so.refactor_iterations = o.refactor_iterations;
        so.switch_iterations = o.switch_iterations;
        so.implicit_springs = implicit_;
        brownian_ = o.brownian;
        so.brownian = brownian_;
        world.brownian.seed = o.brownian_seed;
        brownian_force_.drag = so.drag;
        brownian_stress_.volume = world.cell.volume();
        solve_ = Solve(so);

        stress_.volume = world.cell.volume();
        stress_.when = Stress::When::step_head;
        stress_control_ = o.stress_control;
        stress_.rate_split = stress_control_;
        control_.disp_max = o.disp_max;
        control_.dt_min = o.dt_min;
        control_.dt_max = o.dt_max;
        control_.fixed_dt = o.fixed_dt;
        euler_ = euler;
        drag_ = so.drag;
        spring_dt_bound_ = o.spring_dt_bound;
        if (o.contacts) bound_springs(o, world);

        for (Pipeline* p : {&init_, &eval_, &step_, &restore_}) p->set_serial(serial);
        build_init();
        build_restore();
        build_eval();
        euler_ ? build_euler_step() : build_pc_step();
        for (Pipeline* p : {&init_, &eval_, &step_, &restore_}) p->check_access();
    }

    void initialise(components::World&) override { init_.run(); }
    void evaluate(components::World&) override
    {
        eval_.run();
        if (controlling()) restore_.run();   // the pair forces at the rate the solve chose
    }
    void step(components::World&) override
    {
        world_.stress_request = {stress_requested_ || controlling(), controlling()};
        step_.run();
        stress_requested_ = false;
    }
    void control_changed(components::World&) override { restore_.run(); }
    void request_stress(bool on) override { stress_requested_ = on; }
    void observe(components::World& world, bool accumulate) override { Observe{}(world, accumulate); }
    void restore(components::World& world) override
    {
        neighbours_.adopt(world);
        stiffness_changed(world);   // the loaded stiffnesses, and the forces of the loaded state
        solve_.restore(world);
    }
    void stiffness_changed(components::World& world) override
    {
        take_stiffness(world.stiffness);
        if (with_contacts_) bound_springs_by(world);
        restore_.run();
    }
    std::vector<std::string> warnings() const override { return warnings_; }
    std::string schedule_dot() const override { return step_.to_dot(); }
    std::vector<std::pair<std::string, double>> step_timings() const override { return step_.timings(); }

private:
    components::World& world_;
    model::LubricationChoice lubrication_choice_;
    model::ContactLaw law_;
    Neighbours neighbours_;
    Lubrication lubrication_;
    Contacts contacts_, corrector_contacts_;
    RollingResistance rolling_resistance_, corrector_rolling_resistance_;
    std::optional<double> kr_, kw_;
    bool with_rolling_ = false;
    Repulsion repulsion_;
    Solve solve_;
    BrownianForce brownian_force_;
    BrownianStress brownian_stress_;
    bool brownian_ = false;
    Stress stress_;
    StepControl control_;
    bool with_repulsion_ = true, with_contacts_ = true, euler_ = false, implicit_ = false;
    double drag_ = 1, spring_dt_bound_ = 0;
    int stick_slip_iterations_ = 0;
    std::vector<std::string> warnings_;
    bool stress_requested_ = false;
    bool stress_control_ = false;   // some stage holds the stress: the rate-control nodes are wired
    Pipeline init_, eval_, step_, restore_;

    bool controlling() const { return stress_control_ && world_.control.stress_target > 0; }

    // Stress control: after a split solve and its stress, the rate that meets the target (stage 0:
    // the state's own solve, 1: the corrector's).
    NodeId add_rate_control(Pipeline& p, NodeId stress, int stage)
    {
        RateControl control{stage, stage == 0 ? &components::World::stress : &components::World::corrector_stress};
        const NodeId id = p.add("rate_control" + std::string(stage ? "_corrector" : ""), RateControl::access(),
                                [control, this] { control(world_); });
        p.after(stress, id);
        return id;
    }

    // A stage's solve, then (implicit springs) re-solves while the stick/slip states its velocities
    // lead to differ from the ones it assumed, at most stick_slip_iterations times (physics.md 8.5).
    void solve_stage(Columns columns, int stage)
    {
        solve_.solve(world_, columns, stage);
        if (stick_slip_iterations_ == 0) return;
        const StickSlip trial{law_, stage == 1};
        auto& counts = world_.contact_trial;
        for (int k = 0; k < stick_slip_iterations_; ++k) {
            const std::size_t changes = trial(world_);
            if (changes == 0) break;
            counts.changes += changes;
            ++counts.resolves;
            counts.partial = true;   // the pass's touched contacts alone change their forces
            (stage == 1 ? corrector_contacts_ : contacts_)(world_);
            solve_.solve(world_, columns, stage);
        }
        end_stick_slip(world_);
    }
    static runtime::Access solve_stage_access()
    {
        runtime::Access a = Solve::access();
        for (const runtime::Access& b : {Contacts::access(), StickSlip::access()}) {
            a.reads.insert(a.reads.end(), b.reads.begin(), b.reads.end());
            a.writes.insert(a.writes.end(), b.writes.begin(), b.writes.end());
        }
        return a;
    }

    PairUpdate pair_update(PairStage stage) const { return PairUpdate{stage, neighbours_.lub_max_gap, law_}; }

    // The stiffnesses in use enter the contact law, the dashpot (4 kn t_c) and both contact systems.
    void take_stiffness(const components::ContactStiffness& k)
    {
        law_.kn = k.kn;
        law_.kt = k.kt;
        law_.rolling.kr = kr_ ? *kr_ : k.kt;
        law_.rolling.kw = kw_ ? *kw_ : k.kt;
        lubrication_.law = model::lubrication_law(lubrication_choice_, k.kn);
        contacts_.law = corrector_contacts_.law = law_;
        rolling_resistance_.law = corrector_rolling_resistance_.law = law_;
        contacts_.dashpot = corrector_contacts_.dashpot = lubrication_.law;
    }

    // The fastest spring rate of the radii present (physics.md 8.5).
    SpringRate fastest_spring(const components::World& world) const
    {
        const auto& radius = world.particles.radius;
        const double lo = radius.size() ? radius.minCoeff() : 1.0, hi = radius.size() ? radius.maxCoeff() : 1.0;
        SpringRate worst;
        for (const auto& [ai, aj] : {std::pair{lo, lo}, std::pair{lo, hi}, std::pair{hi, hi}}) {
            const SpringRate r = spring_rate(ai, aj, law_, lubrication_.law, drag_);
            if (r.rate > worst.rate) worst = r;
        }
        return worst;
    }

    // Bound the adaptive step by spring_dt_bound over the fastest spring rate; returns that rate.
    SpringRate bound_springs_by(const components::World& world)
    {
        const SpringRate worst = fastest_spring(world);
        control_.spring_dt_max = spring_dt_bound_ > 0 && worst.rate > 0 ? spring_dt_bound_ / worst.rate : 0.0;
        return worst;
    }

    // The bound, and with explicit springs one warning when a fixed or minimum step passes the
    // stability limit.
    void bound_springs(const ScheduleOptions& o, const components::World& world)
    {
        const SpringRate worst = bound_springs_by(world);
        if (!(worst.rate > 0)) return;
        if (implicit_) return;
        const double forced = o.fixed_dt ? *o.fixed_dt : o.dt_min;
        if (forced * worst.rate <= 2.0) return;
        const char* key = o.fixed_dt ? "numerics.fixed_dt" : "numerics.dt_min";
        char line[512];
        std::snprintf(line, sizeof line,
                      "warning: explicit springs are unresolved: %s = %.3g gives kt*M_t*dt = %.3g and "
                      "max(kt*M_t, kn*M_n)*dt = %.3g (stable only below 2; M_t = %.3g, M_n = %.3g); set "
                      "numerics.contact_integrator = \"implicit\" or %s <= %.3g",
                      key, forced, worst.tangential * forced, worst.rate * forced, worst.mobility_t,
                      worst.mobility_n, key, 1.0 / worst.rate);
        warnings_.emplace_back(line);
    }

    // Lubrication, contacts and repulsion side by side after `before`; returns their ids.
    // `corrector`: the forces of the predicted state, which the corrector solves with.
    std::vector<NodeId> add_forces(Pipeline& p, NodeId before, bool corrector = false)
    {
        std::vector<NodeId> ids;
        ids.push_back(p.add_system(lubrication_, world_));
        if (with_contacts_) ids.push_back(p.add_system(corrector ? corrector_contacts_ : contacts_, world_));
        if (with_rolling_)
            ids.push_back(p.add_system(corrector ? corrector_rolling_resistance_ : rolling_resistance_, world_));
        if (with_repulsion_) ids.push_back(p.add_system(repulsion_, world_));
        for (NodeId id : ids) p.after(before, id);
        return ids;
    }

    // A stage's pair update, then (rolling resistance) its rolling update: the first and the last node.
    struct StageNodes {
        NodeId first, last;
    };
    StageNodes add_stage(Pipeline& p, PairStage stage)
    {
        // Built at each call: the law's stiffnesses may have moved since the graph was wired.
        const NodeId update = p.add(std::string(PairUpdate::name) + "_" + stage_name(stage), PairUpdate::access(),
                                    [stage, this] { pair_update(stage)(world_); });
        if (!with_rolling_) return {update, update};
        const NodeId rolling = p.add(std::string(RollingUpdate::name) + "_" + stage_name(stage), RollingUpdate::access(),
                                     [stage, this] { RollingUpdate{stage, law_}(world_); });
        p.after(update, rolling);
        return {update, rolling};
    }

    static const char* stage_name(PairStage s)
    {
        switch (s) {
        case PairStage::refresh: return "refresh";
        case PairStage::predictor: return "predictor";
        case PairStage::corrector: return "corrector";
        case PairStage::euler: return "euler";
        }
        return "?";
    }

    // Neighbour search, then (after a rebuild) a geometry refresh of the new list.
    NodeId add_neighbours(Pipeline& p, NodeId before, bool always_refresh)
    {
        const NodeId nb = p.add_system(neighbours_, world_);
        if (before >= 0) p.after(before, nb);
        const NodeId rf = p.add("pair_update_refresh", PairUpdate::access(), [always_refresh, this] {
            if (always_refresh || world_.neighbours.rebuilt_this_step) pair_update(PairStage::refresh)(world_);
        });
        p.after(nb, rf);
        if (!with_rolling_) return rf;
        const NodeId rolling = p.add("rolling_update_refresh", RollingUpdate::access(), [always_refresh, this] {
            if (always_refresh || world_.neighbours.rebuilt_this_step) RollingUpdate{PairStage::refresh, law_}(world_);
        });
        p.after(rf, rolling);
        return rolling;
    }

    void build_init()
    {
        const NodeId rf = add_neighbours(init_, -1, true);
        add_forces(init_, rf);
    }

    // The forces of the loaded pair state (they are pure functions of it).
    void build_restore()
    {
        const NodeId start = restore_.add("restore_start", runtime::Access{}, [] {});
        add_forces(restore_, start);
    }

    void build_eval()
    {
        const NodeId solve = eval_.add("solve", Solve::access(), [this] { solve_(world_); });
        Stress always = stress_;
        always.when = Stress::When::always;
        const NodeId stress = eval_.add("stress", Stress::access(), [always, this] { always(world_); });
        eval_.after(solve, stress);
        NodeId last = stress;
        if (brownian_) {
            BrownianStress kinetic = brownian_stress_;
            kinetic.without_step = true;
            last = eval_.add("brownian_stress", BrownianStress::access(), [kinetic, this] { kinetic(world_); });
            eval_.after(stress, last);
        }
        if (stress_control_) add_rate_control(eval_, last, 0);
    }

    // The head of every step: the solve at the state at t, then the (optional) stress of that
    // state beside the step start; returns {stress, step_start}.
    std::pair<NodeId, NodeId> add_step_head(Pipeline& p, const char* solve_name)
    {
        // The split by origin only where the stress of this state is wanted.
        const NodeId solve = p.add(solve_name, solve_stage_access(), [this] {
            solve_stage(stress_requested_ ? Columns::origin : controlling() ? Columns::rate_free : Columns::total, 0);
        });
        // Implicit springs and the thermal force need dt before the solve: it comes from the last one.
        const bool size_first = implicit_ || brownian_;
        if (size_first) {
            const NodeId size = p.add("step_size", StepSize::access(), [this] { StepSize{control_}(world_); });
            if (brownian_) {
                const NodeId thermal = p.add_system(brownian_force_, world_);
                p.after(size, thermal);
                p.after(thermal, solve);
            } else {
                p.after(size, solve);
            }
        }
        const NodeId stress = p.add_system(stress_, world_);
        const NodeId start =
            p.add("step_start", StepStart::access(), [size_first, this] { StepStart{control_, !size_first}(world_); });
        p.after(solve, stress);
        if (!stress_control_) {
            p.after(solve, start);
            return {stress, start};
        }
        // The step moves with the velocities of the controlled rate.
        const NodeId control = add_rate_control(p, stress, 0);
        p.after(control, start);
        return {control, start};
    }

    // Predictor-corrector (physics.md 8.3).
    void build_pc_step()
    {
        Pipeline& p = step_;
        const auto [stress, start] = add_step_head(p, "solve_predictor");
        const NodeId deform = p.add("deform", Deform::access(), [this] { Deform{}(world_); });
        const NodeId move_pred = p.add("predictor_move", PredictorMove::access(), [this] { PredictorMove{}(world_); });
        p.after(start, {deform, move_pred});
        const StageNodes update_pred = add_stage(p, PairStage::predictor);
        p.after({deform, move_pred, stress}, update_pred.first);
        const auto forces_pred = add_forces(p, update_pred.last, true);
        // With the thermal force split out where the step's stress is wanted (BrownianStress).
        const NodeId solve_corr =
            p.add("solve_corrector", solve_stage_access(), [this] {
                solve_stage(controlling()                                  ? Columns::rate_free
                            : brownian_ && world_.stress_request.head ? Columns::origin
                                                                      : Columns::total,
                            1);
            });
        for (NodeId f : forces_pred) p.after(f, solve_corr);
        const NodeId move_corr = p.add("corrector_move", CorrectorMove::access(), [this] { CorrectorMove{}(world_); });
        if (!stress_control_) {
            p.after(solve_corr, move_corr);
        } else {
            // The corrector's velocity at the rate of the predicted state (second order in the rate too).
            Stress corrector = stress_;
            corrector.when = Stress::When::corrector;
            corrector.into = &components::World::corrector_stress;
            const NodeId stress_corr =
                p.add("stress_corrector", Stress::access(), [corrector, this] { corrector(world_); });
            p.after(solve_corr, stress_corr);
            p.after(add_rate_control(p, stress_corr, 1), move_corr);
        }
        const StageNodes update_corr = add_stage(p, PairStage::corrector);
        p.after(move_corr, update_corr.first);
        if (brownian_) {
            const NodeId thermal_stress = p.add_system(brownian_stress_, world_);
            p.after(solve_corr, thermal_stress);
            p.after(thermal_stress, update_corr.first);
        }
        const NodeId refresh = add_neighbours(p, update_corr.last, false);
        add_forces(p, refresh);
    }

    // Explicit Euler (physics.md 8.4).
    void build_euler_step()
    {
        Pipeline& p = step_;
        const auto [stress, start] = add_step_head(p, "solve");
        const NodeId deform = p.add("deform", Deform::access(), [this] { Deform{}(world_); });
        p.after(start, deform);
        const NodeId move = p.add("euler_move", EulerMove::access(), [this] { EulerMove{}(world_); });
        p.after(deform, move);
        const StageNodes update = add_stage(p, PairStage::euler);
        p.after({move, stress}, update.first);
        if (brownian_) {   // no drift and no thermal stress but the kinetic part (tests only: the parser refuses it)
            const NodeId thermal_stress = p.add_system(brownian_stress_, world_);
            p.after(stress, thermal_stress);
            p.after(thermal_stress, update.first);
        }
        const NodeId refresh = add_neighbours(p, update.last, false);
        add_forces(p, refresh);
    }
};

}  // namespace

std::unique_ptr<runtime::StepProgram> make_program(const ScheduleOptions& options, components::World& world, bool serial)
{
    return std::make_unique<Program>(options, world, serial);
}

}  // namespace systems
