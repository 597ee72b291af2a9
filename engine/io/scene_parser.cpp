// scene_parser.cpp: reads a TOML scene (toml++), applies --set overrides to the table tree,
// then validates every key once and builds an io::Scene; the first problem found is
// thrown as one model::Error line "where: key = value ...; expected ..." (style.md 9).
#include "engine/io/scene_parser.hpp"

#include "engine/io/stiffness_table.hpp"

#include "engine/model/error.hpp"
#include "engine/model/number_text.hpp"
#include "engine/model/units.hpp"
#include "engine/io/toml_text_check.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace io {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------- value rendering

std::string toml_quoted(std::string_view s)
{
    std::string out = "\"";
    for (const char c : s) {
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\b': out += "\\b"; break;
        case '\t': out += "\\t"; break;
        case '\n': out += "\\n"; break;
        case '\f': out += "\\f"; break;
        case '\r': out += "\\r"; break;
        default:
            if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
                out += buf;
            } else {
                out += c;
            }
        }
    }
    return out + "\"";
}

// Shortest text that reads back to the same double: what the user typed, usually.
// A TOML float literal: keeps a '.' or exponent so that the value stays a float on reparse.
std::string float_literal(std::string text)
{
    if (text.find_first_of(".eEni") == std::string::npos) text += ".0";
    return text;
}

std::string type_name(const toml::node& node)
{
    switch (node.type()) {
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "boolean";
    case toml::node_type::array: return "array";
    case toml::node_type::table: return "table";
    case toml::node_type::date: return "date";
    case toml::node_type::time: return "time";
    case toml::node_type::date_time: return "date-time";
    default: return "none";
    }
}

std::string render(const toml::node& node)
{
    if (const auto* s = node.as_string()) return toml_quoted(s->get());
    if (const auto* i = node.as_integer()) return std::to_string(i->get());
    if (const auto* f = node.as_floating_point()) return float_literal(model::shortest_text(f->get()));
    if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
    if (const auto* a = node.as_array()) {
        std::string out = "[";
        for (std::size_t k = 0; k < a->size(); ++k) out += (k ? ", " : "") + render(*a->get(k));
        return out + "]";
    }
    if (node.is_table()) return "{...}";
    std::ostringstream os;  // dates and times: toml++ prints them in TOML form
    node.visit([&](const auto& v) { os << v; });
    return os.str();
}

// "has type string ("fast")": tables are not spelled out, they can be long.
std::string type_and_value(const toml::node& node)
{
    if (node.is_table()) return "table";
    return type_name(node) + " (" + render(node) + ")";
}

// ---------------------------------------------------------------- ranges

struct Range {
    double lo = -inf, hi = inf;
    bool lo_open = false, hi_open = false;

    bool contains(double x) const
    {
        return std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
    }
    // "phi > 0", "0 < phi < 0.74", "a finite t_c"
    std::string describe(std::string_view name) const
    {
        const std::string n(name);
        const bool has_lo = lo > -inf, has_hi = hi < inf;
        if (has_lo && has_hi)
            return model::shortest_text(lo) + (lo_open ? " < " : " <= ") + n + (hi_open ? " < " : " <= ")
                   + model::shortest_text(hi);
        if (has_lo) return n + (lo_open ? " > " : " >= ") + model::shortest_text(lo);
        if (has_hi) return n + (hi_open ? " < " : " <= ") + model::shortest_text(hi);
        return "a finite " + n;
    }
    // what a type or missing-key message expects: "a number > 0", "a number with 0 < phi < 1"
    std::string expect(std::string_view name) const
    {
        const bool has_lo = lo > -inf, has_hi = hi < inf;
        if (has_lo && has_hi) return "a number with " + describe(name);
        if (has_lo) return "a number" + describe(name).substr(name.size());
        if (has_hi) return "a number" + describe(name).substr(name.size());
        return "a finite number";
    }
};

Range gt(double lo) { return {lo, inf, true, false}; }
Range ge(double lo) { return {lo, inf, false, false}; }
Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
Range open_open(double lo, double hi) { return {lo, hi, true, true}; }
Range closed(double lo, double hi) { return {lo, hi, false, false}; }
Range closed_open(double lo, double hi) { return {lo, hi, false, true}; }
Range finite() { return {}; }

struct IntRange {
    std::int64_t lo;
    std::int64_t hi = std::numeric_limits<std::int64_t>::max();

    std::string describe(std::string_view name) const
    {
        if (hi == std::numeric_limits<std::int64_t>::max())
            return std::string(name) + " >= " + std::to_string(lo);
        return std::to_string(lo) + " <= " + std::string(name) + " <= " + std::to_string(hi);
    }
    std::string expect(std::string_view name) const
    {
        if (hi == std::numeric_limits<std::int64_t>::max()) return "an integer >= " + std::to_string(lo);
        return "an integer with " + describe(name);
    }
};

template <class E>
using Choices = std::vector<std::pair<std::string_view, E>>;

const Choices<model::FlowType> flow_names{
    {"shear", model::FlowType::shear}, {"extension", model::FlowType::extension}, {"mixed", model::FlowType::mixed}};
const Choices<model::LubricationModel> lubrication_names{{"none", model::LubricationModel::none},
                                                  {"normal", model::LubricationModel::normal},
                                                  {"tangential", model::LubricationModel::tangential}};
// physics.lub_cutoff: "auto" resolves by physics.brownian (io::lubrication_choice).
const Choices<std::optional<model::LubricationCutoff>> cutoff_choices{
        {"auto", std::nullopt}, {"sharp", model::LubricationCutoff::sharp}, {"continuous", model::LubricationCutoff::continuous}};
const Choices<model::RepulsionPrefactor> prefactor_names{{"derjaguin", model::RepulsionPrefactor::derjaguin},
                                                  {"unit", model::RepulsionPrefactor::unit}};
const Choices<model::FrictionLaw> friction_names{{"coulomb", model::FrictionLaw::coulomb},
                                             {"critical-load", model::FrictionLaw::critical_load},
                                             {"critical-load-infinite-mu", model::FrictionLaw::critical_load_infinite_mu},
                                             {"bounded", model::FrictionLaw::bounded}};
const Choices<model::AutoStiffness> auto_stiffness_names{{"feedback", model::AutoStiffness::feedback},
                                                   {"rate", model::AutoStiffness::rate}};
const Choices<model::Integrator> integrator_names{{"predictor-corrector", model::Integrator::predictor_corrector},
                                           {"euler", model::Integrator::euler}};
const Choices<model::ContactIntegrator> contact_integrator_names{{"implicit", model::ContactIntegrator::implicit_springs},
                                                          {"explicit", model::ContactIntegrator::explicit_springs}};
const Choices<model::Ordering> ordering_names{
    {"auto", model::Ordering::automatic}, {"amd", model::Ordering::amd}, {"metis", model::Ordering::metis}, {"cholmod", model::Ordering::cholmod}};
const Choices<model::Solver> solver_names{
    {"direct", model::Solver::direct}, {"pcg", model::Solver::pcg}, {"block-jacobi", model::Solver::block_jacobi},
    {"incomplete-cholesky", model::Solver::incomplete_cholesky}, {"auto", model::Solver::automatic}};

template <class E>
std::string one_of(const Choices<E>& choices)
{
    std::string out = "one of ";
    for (std::size_t k = 0; k < choices.size(); ++k)
        out += (k ? ", " : "") + std::string(choices[k].first);
    return out;
}

template <class E>
std::string_view name_of(const Choices<E>& choices, E value)
{
    for (const auto& [name, v] : choices)
        if (v == value) return name;
    return "?";
}

std::string join(const std::vector<std::string_view>& items)
{
    std::string out;
    for (std::size_t k = 0; k < items.size(); ++k) out += (k ? ", " : "") + std::string(items[k]);
    return out;
}

// ---------------------------------------------------------------- the parse context

struct Context {
    std::string source;                          // file name or caller's label, for messages
    std::optional<std::filesystem::path> base;   // scene file's folder, if it came from a file
    toml::table root;
    // dotted key -> "--set key=value" for every key an override wrote; a key's messages name
    // the override (its longest prefix here) instead of file:line.
    std::map<std::string, std::string> origins;

    const std::string* override_of(std::string key) const
    {
        while (true) {
            if (const auto it = origins.find(key); it != origins.end()) return &it->second;
            const auto dot = key.rfind('.');
            if (dot == std::string::npos) return nullptr;
            key.resize(dot);
        }
    }

    std::string where(const std::string& key, const toml::source_region* region) const
    {
        if (const auto* o = override_of(key)) return *o;
        if (region && region->begin.line > 0) return source + ":" + std::to_string(region->begin.line);
        return source;
    }

    [[noreturn]] void fail(const std::string& key, const toml::source_region* region,
                           const std::string& what) const
    {
        throw model::Error(where(key, region) + ": " + what);
    }
};

// One table of the scene ("run", "particles.generator"); a missing table reads as empty.
class Section {
public:
    Section(const Context& ctx, const toml::table* table, std::string path)
        : ctx_(ctx), table_(table), path_(std::move(path))
    {
    }

    const toml::node* node(std::string_view key) const { return table_ ? table_->get(key) : nullptr; }
    bool has(std::string_view key) const { return node(key) != nullptr; }
    std::string full(std::string_view key) const { return path_ + "." + std::string(key); }

    [[noreturn]] void fail(std::string_view key, const std::string& what) const
    {
        const auto* n = node(key);
        ctx_.fail(full(key), n ? &n->source() : nullptr, what);
    }
    [[noreturn]] void wrong_type(std::string_view key, const std::string& expected) const
    {
        fail(key, full(key) + " has type " + type_and_value(*node(key)) + "; expected " + expected);
    }
    [[noreturn]] void out_of_range(std::string_view key, const std::string& expected) const
    {
        fail(key, full(key) + " = " + render(*node(key)) + " is out of range; expected " + expected);
    }
    [[noreturn]] void missing(std::string_view key, const std::string& expected) const
    {
        throw model::Error(ctx_.source + ": missing required key " + full(key) + " (" + expected + ")");
    }

    // Unknown keys: the first in file order (overrides, which have no line, last).
    void allow(const std::vector<std::string_view>& allowed) const
    {
        if (!table_) return;
        const toml::key* first = nullptr;
        auto order = [&](const toml::key& k) {
            const bool from_override = ctx_.override_of(full(k.str())) != nullptr;
            return from_override || k.source().begin.line == 0 ? std::numeric_limits<std::uint32_t>::max()
                                                               : k.source().begin.line;
        };
        for (const auto& [k, v] : *table_) {
            if (std::find(allowed.begin(), allowed.end(), k.str()) != allowed.end()) continue;
            if (!first || order(k) < order(*first)) first = &k;
        }
        if (first) {
            const std::string key = full(first->str());
            const bool is_table = table_->get(first->str())->is_table();
            ctx_.fail(key, &first->source(),
                      (is_table ? "unknown table [" + key + "]" : "unknown key " + key) + " (allowed in ["
                          + path_ + "]: " + join(allowed) + ")");
        }
    }

    std::optional<double> number(std::string_view key, const Range& range, bool required = false) const
    {
        const auto* n = node(key);
        if (!n) {
            if (required) missing(key, range.expect(key));
            return std::nullopt;
        }
        double x = 0;
        if (const auto* i = n->as_integer()) x = static_cast<double>(i->get());
        else if (const auto* f = n->as_floating_point()) x = f->get();
        else wrong_type(key, range.expect(key));
        if (!range.contains(x)) out_of_range(key, range.describe(key));
        return x;
    }

    std::optional<std::int64_t> integer(std::string_view key, const IntRange& range) const
    {
        const auto* n = node(key);
        if (!n) return std::nullopt;
        const auto* i = n->as_integer();
        if (!i) wrong_type(key, range.expect(key));
        if (i->get() < range.lo || i->get() > range.hi) out_of_range(key, range.describe(key));
        return i->get();
    }

    std::optional<bool> boolean(std::string_view key) const
    {
        const auto* n = node(key);
        if (!n) return std::nullopt;
        const auto* b = n->as_boolean();
        if (!b) wrong_type(key, "true or false");
        return b->get();
    }

    std::optional<std::string> text(std::string_view key, const std::string& what) const
    {
        const auto* n = node(key);
        if (!n) return std::nullopt;
        const auto* s = n->as_string();
        if (!s) wrong_type(key, "a string (" + what + ")");
        if (s->get().empty())
            fail(key, full(key) + " = \"\" is not allowed; expected a non-empty string (" + what + ")");
        return s->get();
    }

    template <class E>
    std::optional<E> choice(std::string_view key, const Choices<E>& choices, bool required = false) const
    {
        const auto* n = node(key);
        if (!n) {
            if (required) missing(key, one_of(choices));
            return std::nullopt;
        }
        const auto* s = n->as_string();
        if (!s) wrong_type(key, one_of(choices));
        for (const auto& [name, value] : choices)
            if (s->get() == name) return value;
        fail(key, full(key) + " = " + render(*n) + " is not allowed; expected " + one_of(choices));
    }

    const toml::table* subtable(std::string_view key) const
    {
        const auto* n = node(key);
        if (!n) return nullptr;
        if (!n->is_table()) wrong_type(key, "a table");
        return n->as_table();
    }

    const std::string& path() const { return path_; }

private:
    const Context& ctx_;
    const toml::table* table_;
    std::string path_;
};

template <class T>
void set_if(std::optional<T> v, T& field)
{
    if (v) field = *v;
}

// ---------------------------------------------------------------- overrides

std::string trim(std::string_view s)
{
    const auto b = s.find_first_not_of(" \t");
    if (b == std::string_view::npos) return {};
    const auto e = s.find_last_not_of(" \t");
    return std::string(s.substr(b, e - b + 1));
}

// The key parts of `key` as TOML reads them (so quoted keys work): parse "key = 0" and walk
// the chain of one-entry tables it makes.
std::vector<std::string> override_key_parts(const std::string& key, const std::string& label)
{
    const auto invalid = [&] {
        return model::Error(label + ": " + toml_quoted(key) + " is not a valid key; expected dotted.key=value");
    };
    // One line: a line break could hide table headers, a comment could hide the key; and
    // nothing toml++ 3.3 mishandles (engine/io/toml_text_check.hpp).
    if (key.find_first_of("\r\n") != std::string::npos || find_toml_text_problem(key + " = 0")) throw invalid();
    toml::table t;
    try {
        t = toml::parse(key + " = 0", label);
    } catch (const toml::parse_error&) {
        throw invalid();
    }
    std::vector<std::string> parts;
    const toml::table* at = &t;
    while (at && at->size() == 1) {
        const auto it = at->begin();
        parts.emplace_back(it->first.str());
        at = it->second.as_table();
    }
    if (parts.empty() || at) throw invalid();  // "# comment": no key at all
    return parts;
}

// Moves the value of `node` (any TOML type) into table[key], replacing what was there.
void put(toml::table& table, const std::string& key, toml::node&& node)
{
    std::move(node).visit([&](auto&& v) { table.insert_or_assign(key, std::move(v)); });
}

void erase_key(Context& ctx, toml::table* table, const std::string& dotted, std::string_view key)
{
    if (table) table->erase(key);
    const std::string prefix = dotted + ".";
    for (auto it = ctx.origins.begin(); it != ctx.origins.end();)
        it = (it->first == dotted || it->first.starts_with(prefix)) ? ctx.origins.erase(it) : std::next(it);
}

void apply_override(Context& ctx, const std::string& spec)
{
    std::string label = "--set ";
    for (const char c : spec) label += c == '\n' ? "\\n" : c == '\r' ? "\\r" : std::string(1, c);  // one line
    const auto eq = spec.find('=');
    const std::string key = eq == std::string::npos ? std::string{} : trim(spec.substr(0, eq));
    if (key.empty()) throw model::Error(label + ": expected dotted.key=value (e.g. physics.mu=0.5)");
    const std::string value = trim(spec.substr(eq + 1));
    const auto parts = override_key_parts(key, label);

    // A TOML value if it reads as one (0.5, true, [5, 5, 2]), otherwise the text as a string
    // (so that run.flow=extension works without quotes).  A newline would smuggle in more keys.
    toml::table snippet;
    bool parsed = false;
    if (value.find_first_of("\r\n") == std::string::npos && !find_toml_text_problem(key + " = " + value)) {
        try {
            snippet = toml::parse(key + " = " + value, label);
            parsed = true;
        } catch (const toml::parse_error&) {
        }
    }
    if (!parsed) {
        try {
            snippet = toml::parse(key + " = " + toml_quoted(value), label);
        } catch (const toml::parse_error& e) {
            throw model::Error(label + ": TOML syntax error: " + std::string(e.description()));
        }
    }

    toml::table* src = &snippet;
    toml::table* dst = &ctx.root;
    std::string dotted;
    for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
        dotted += (k ? "." : "") + parts[k];
        src = src->get(parts[k])->as_table();
        // "run = 5" in the file stays an error, not silently replaced by a table.
        if (const auto* existing = dst->get(parts[k]); existing && !existing->is_table())
            ctx.fail(dotted, &existing->source(),
                     dotted + " has type " + type_and_value(*existing) + "; expected a table");
        if (!dst->get(parts[k])) {
            dst->insert_or_assign(parts[k], toml::table{});
            ctx.origins[dotted] = label;  // the table itself came from here
        }
        dst = dst->get(parts[k])->as_table();
    }
    const std::string& leaf = parts.back();
    dotted += (parts.size() > 1 ? "." : "") + leaf;
    erase_key(ctx, nullptr, dotted, leaf);  // forget origins of keys this value replaces
    put(*dst, leaf, std::move(*src->get(leaf)));
    ctx.origins[dotted] = label;

    // "The later wins" between alternatives that may not be combined.
    auto* particles = ctx.root.get_as<toml::table>("particles");
    if (dotted == "particles.config" || dotted.starts_with("particles.config."))
        erase_key(ctx, particles, "particles.generator", "generator");
    if (dotted == "particles.generator" || dotted.starts_with("particles.generator."))
        erase_key(ctx, particles, "particles.config", "config");
    auto* run = ctx.root.get_as<toml::table>("run");
    if (run && dotted == "run.stress") erase_key(ctx, run, "run.rate", "rate");
    if (run && dotted == "run.rate") {
        erase_key(ctx, run, "run.stress", "stress");
        erase_key(ctx, run, "run.control", "control");
    }
    auto* physics = ctx.root.get_as<toml::table>("physics");
    if (physics && dotted == "physics.mu") {
        erase_key(ctx, physics, "physics.mu_static", "mu_static");
        erase_key(ctx, physics, "physics.mu_dynamic", "mu_dynamic");
    }
    if (physics && (dotted == "physics.mu_static" || dotted == "physics.mu_dynamic") && physics->get("mu")) {
        // mu gave both coefficients: keep it for the one not overridden.
        for (const char* other : {"mu_static", "mu_dynamic"})
            if (!physics->get(other)) {
                physics->get("mu")->visit([&](const auto& v) { physics->insert_or_assign(other, v); });
                ctx.origins[std::string("physics.") + other] = label;
            }
        erase_key(ctx, physics, "physics.mu", "mu");
    }
}

// ---------------------------------------------------------------- validation

const Choices<model::Control> control_names{{"rate", model::Control::rate}, {"stress", model::Control::stress}};

// One [[run.stage]] table: a strain and exactly one of rate, stress.
Stage read_stage(const Context& ctx, const toml::node& node, std::size_t index)
{
    const std::string path = "run.stage[" + std::to_string(index) + "]";
    const auto* table = node.as_table();
    if (!table)
        ctx.fail(path, &node.source(), path + " has type " + type_and_value(node) + "; expected a table ([[run.stage]])");
    const Section st(ctx, table, path);
    st.allow({"rate", "stress", "strain", "transient"});
    const auto at = [&] { return ctx.where(path, &table->source()) + ": "; };
    Stage stage;
    const auto strain = st.number("strain", gt(0));
    if (!strain) throw model::Error(at() + path + " has no strain; expected strain > 0 (the strain the stage lasts)");
    stage.strain = *strain;
    const auto rate = st.number("rate", gt(0)), stress = st.number("stress", gt(0));
    if (rate && stress)
        st.fail("stress", path + " sets rate = " + render(*st.node("rate")) + " and stress = " + render(*st.node("stress")) +
                              "; expected one of them (rate > 0 or stress > 0)");
    if (!rate && !stress)
        throw model::Error(at() + path + " sets neither rate nor stress; expected one of them (rate > 0 or stress > 0)");
    stage.control = stress ? model::Control::stress : model::Control::rate;
    stage.value = stress ? *stress : *rate;
    stage.transient = st.number("transient", ge(0));
    if (stage.transient && *stage.transient >= stage.strain)
        st.out_of_range("transient", "0 <= transient < strain (" + model::shortest_text(stage.strain) + ")");
    return stage;
}

void read_run(const Context& ctx, Scene& s)
{
    const Section run(ctx, ctx.root.get_as<toml::table>("run"), "run");
    run.allow({"flow", "rate", "strain", "beta3", "control", "stress", "stage"});
    s.flow = *run.choice("flow", flow_names, true);
    // beta3 names a mixed flow; shear (beta3 = 1) and extension (0) have their own names.
    const auto beta3 = run.number("beta3", closed_open(0, 1), s.flow == model::FlowType::mixed);
    if (beta3 && s.flow != model::FlowType::mixed)
        run.fail("beta3", "run.beta3 is for run.flow = \"mixed\" (shear is beta3 = 1, extension beta3 = 0)");
    if (beta3) s.beta3 = *beta3;

    if (const auto* stages = run.node("stage")) {
        // A sequence: each stage names its own rate or stress and strain.
        for (const char* key : {"rate", "stress", "strain", "control"})
            if (run.has(key))
                run.fail(key, std::string("run.") + key + " is set beside [[run.stage]]; a sequence gives " +
                                  (std::string(key) == "strain" ? "each stage its strain" : "each stage its rate or stress"));
        const auto* list = stages->as_array();
        if (!list || list->empty() || !list->is_array_of_tables())
            run.wrong_type("stage", "one or more [[run.stage]] tables");
        s.strain = 0;
        for (std::size_t k = 0; k < list->size(); ++k) {
            s.stages.push_back(read_stage(ctx, *list->get(k), k + 1));
            s.strain += s.stages.back().strain;
        }
        const Stage& first = s.stages.front();
        s.control = first.control;
        s.rate = first.control == model::Control::rate ? first.value : model::stress_start_rate(first.value);
        if (first.control == model::Control::stress) s.stress = first.value;
        return;
    }
    set_if(run.choice("control", control_names), s.control);
    set_if(run.number("strain", gt(0)), s.strain);
    if (s.control == model::Control::rate) {
        if (run.has("stress"))
            run.fail("stress", "run.stress = " + render(*run.node("stress")) +
                                   " is for run.control = \"stress\"; with run.control = \"rate\" set run.rate");
        // rate = 0 is rest (equilibrium), where only thermal forces move the particles (physics.md 16);
        // a mistyped physics.brownian is reported by read_physics.
        const auto* physics = ctx.root.get_as<toml::table>("physics");
        const bool thermal = physics && physics->get_as<bool>("brownian") && physics->get_as<bool>("brownian")->get();
        s.rate = *run.number("rate", thermal ? ge(0) : gt(0), true);
        return;
    }
    if (run.has("rate"))
        run.fail("rate", "run.rate = " + render(*run.node("rate")) + " and run.stress" +
                             (run.has("stress") ? " = " + render(*run.node("stress")) : std::string()) +
                             " are both set; under run.control = \"stress\" the rate follows from run.stress (remove run.rate)");
    s.stress = *run.number("stress", gt(0), true);
    s.rate = model::stress_start_rate(s.stress);
}

void read_generator(const Section& g, GeneratorSpec& gen)
{
    g.allow({"n", "phi", "size_ratio", "large_volume_fraction", "aspect", "seed"});
    if (const auto n = g.integer("n", {2, 10'000'000})) gen.n = static_cast<int>(*n);
    set_if(g.number("phi", open_open(0, 0.74)), gen.phi);
    set_if(g.number("size_ratio", closed(1, 10)), gen.size_ratio);
    set_if(g.number("large_volume_fraction", closed(0, 1)), gen.large_volume_fraction);
    if (const auto* n = g.node("aspect")) {
        const std::string expected = "an array of three numbers > 0 (Lx, Ly, Lz)";
        const auto* a = n->as_array();
        if (!a) g.wrong_type("aspect", expected);
        if (a->size() != 3)
            g.fail("aspect", g.full("aspect") + " = " + render(*a) + " is not allowed; expected " + expected);
        for (std::size_t k = 0; k < 3; ++k) {
            const auto* e = a->get(k);
            if (!e->is_number()) g.wrong_type("aspect", expected);
            gen.aspect[k] = e->is_integer() ? static_cast<double>(e->as_integer()->get())
                                            : e->as_floating_point()->get();
            if (!gt(0).contains(gen.aspect[k])) g.out_of_range("aspect", "three numbers > 0");
        }
    }
    if (const auto seed = g.integer("seed", {0})) gen.seed = static_cast<std::uint64_t>(*seed);
}

void read_particles(const Context& ctx, Scene& s)
{
    const Section p(ctx, ctx.root.get_as<toml::table>("particles"), "particles");
    p.allow({"config", "generator"});
    auto config = p.text("config", "a configuration file");
    const auto* generator = p.subtable("generator");
    if (config && generator)
        p.fail("generator", "particles.config and particles.generator are both given; expected exactly one of them");
    if (!config && !generator)
        throw model::Error(ctx.source
                    + ": missing required key particles.config or particles.generator (exactly one of them)");
    if (config) {
        // Relative to the scene file, so a scene and its configuration travel together;
        // a path given on the command line is the user's, relative to where they are.
        const std::filesystem::path path(*config);
        if (ctx.base && path.is_relative() && !ctx.override_of("particles.config"))
            config = (*ctx.base / path).lexically_normal().string();
        s.particles.config = *config;
    } else {
        GeneratorSpec gen;
        read_generator(Section(ctx, generator, "particles.generator"), gen);
        s.particles.generator = gen;
    }
}

void read_physics(const Context& ctx, Scene& s)
{
    const Section p(ctx, ctx.root.get_as<toml::table>("physics"), "physics");
    auto& ph = s.physics;
    p.allow({"lubrication", "lub_regularisation", "lub_max_gap", "lub_cutoff", "drag", "repulsion", "repulsion_length",
             "repulsion_prefactor", "contacts", "mu", "mu_static", "mu_dynamic", "friction", "critical_load",
             "max_tangential_force", "cohesion", "mu_rolling", "kr", "mu_twisting", "kw", "brownian", "brownian_seed", "repulsion_strength", "kn", "kt",
             "stiffness_table", "auto_stiffness", "overlap_target", "stretch_target", "stiffness_window",
             "contact_relaxation_time"});
    set_if(p.choice("lubrication", lubrication_names), ph.lubrication);
    set_if(p.number("lub_regularisation", open_open(0, 1)), ph.lub_regularisation);
    set_if(p.number("lub_max_gap", open_closed(0, 2)), ph.lub_max_gap);
    set_if(p.choice("lub_cutoff", cutoff_choices), ph.lub_cutoff);
    set_if(p.number("drag", gt(0)), ph.drag);
    set_if(p.boolean("repulsion"), ph.repulsion);
    set_if(p.number("repulsion_length", open_closed(0, 1)), ph.repulsion_length);
    set_if(p.choice("repulsion_prefactor", prefactor_names), ph.repulsion_prefactor);
    set_if(p.boolean("contacts"), ph.contacts);

    // mu sets both coefficients; otherwise mu_static defaults to 1 and mu_dynamic to mu_static.
    if (p.has("mu"))
        for (const char* split : {"mu_static", "mu_dynamic"})
            if (p.has(split))
                p.fail(split, p.full(split) + " = " + render(*p.node(split)) + " may not be combined with "
                                  + "physics.mu; expected either mu or mu_static and mu_dynamic");
    if (const auto mu = p.number("mu", ge(0))) ph.mu_static = ph.mu_dynamic = *mu;
    if (const auto ms = p.number("mu_static", ge(0))) ph.mu_static = ph.mu_dynamic = *ms;
    if (const auto md = p.number("mu_dynamic", ge(0))) {
        ph.mu_dynamic = *md;
        if (ph.mu_dynamic > ph.mu_static)
            p.out_of_range("mu_dynamic", "mu_dynamic <= mu_static (" + model::shortest_text(ph.mu_static) + ")");
    }
    set_if(p.choice("friction", friction_names), ph.friction);
    set_if(p.number("critical_load", gt(0)), ph.critical_load);
    set_if(p.number("max_tangential_force", gt(0)), ph.max_tangential_force);
    set_if(p.number("cohesion", ge(0)), ph.cohesion);
    // The cohesive force is a fixed force in F_0 units, so it scales as 1/rate in the solve's units;
    // the rate control of physics.md 8.7 rescales only what the repulsion drives.
    if (ph.cohesion > 0 && (s.control == model::Control::stress || !s.stages.empty()))
        p.fail("cohesion", "physics.cohesion > 0 needs run.control = \"rate\" and no [[run.stage]]: stress "
                           "control does not rescale the cohesive force with the rate");

    set_if(p.number("mu_rolling", ge(0)), ph.mu_rolling);
    set_if(p.number("mu_twisting", ge(0)), ph.mu_twisting);
    // kr, kw: "kt" (the tangential stiffness in use, which the feedback moves) or a fixed number.
    for (const auto& [key, target] : {std::pair{"kr", &ph.kr}, std::pair{"kw", &ph.kw}}) {
        if (const auto* k = p.node(key); k && k->as_string()) {
            if (k->as_string()->get() != "kt")
                p.fail(key, p.full(key) + " = " + render(*k) + " is not allowed; expected \"kt\" or a number > 0");
            target->reset();
        } else {
            *target = p.number(key, gt(0));
        }
    }

    set_if(p.boolean("brownian"), ph.brownian);
    if (const auto seed = p.integer("brownian_seed", {0})) ph.brownian_seed = static_cast<std::uint64_t>(*seed);
    // kT is 1 / rate in the solve's units at every step, so stages of several rates (Peclet numbers)
    // need nothing more; stress control changes the rate inside a step, after the force is drawn.
    set_if(p.number("repulsion_strength", gt(0)), ph.repulsion_strength);
    if (p.has("repulsion_strength") && !ph.brownian && ph.repulsion_strength != 1.0)
        p.fail("repulsion_strength", "physics.repulsion_strength needs physics.brownian = true: without thermal "
                                     "forces F_R(0) is the force unit itself");
    if (ph.brownian && s.control == model::Control::stress)
        p.fail("brownian", "physics.brownian = true needs run.control = \"rate\": the thermal force is drawn "
                           "at the step's rate, which stress control changes within the step");

    if (const auto* kn = p.node("kn")) {
        const std::string expected = "\"auto\" or a number > 0";
        if (const auto* str = kn->as_string()) {
            if (str->get() != "auto")
                p.fail("kn", "physics.kn = " + render(*kn) + " is not allowed; expected " + expected);
        } else if (kn->is_number()) {
            const double x = kn->is_integer() ? static_cast<double>(kn->as_integer()->get())
                                              : kn->as_floating_point()->get();
            if (!gt(0).contains(x)) p.out_of_range("kn", "kn > 0 or \"auto\"");
            ph.kn = x;
        } else {
            p.wrong_type("kn", expected);
        }
    }
    ph.kt = p.number("kt", gt(0));  // unset = kn / 2
    if (auto table = p.text("stiffness_table", "a stiffness table file")) {
        if (p.has("kn") || p.has("kt"))
            p.fail("stiffness_table", "physics.stiffness_table may not be combined with physics.kn or physics.kt; "
                                      "expected either the table or the stiffnesses");
        const std::filesystem::path path(*table);
        if (s.control == model::Control::stress || !s.stages.empty())
            p.fail("stiffness_table", "physics.stiffness_table fixes kn, kt by the run's one rate; it needs "
                                      "run.control = \"rate\" and no [[run.stage]] (use kn = \"auto\" there)");
        if (ctx.base && path.is_relative() && !ctx.override_of("physics.stiffness_table"))
            table = (*ctx.base / path).lexically_normal().string();
        const StiffnessRow row = stiffness_for_rate(read_stiffness_table(*table), s.rate, *table);
        ph.kn = row.kn;
        ph.kt = row.kt;
        ph.stiffness_table = *table;
    }
    set_if(p.choice("auto_stiffness", auto_stiffness_names), ph.auto_stiffness);
    set_if(p.number("overlap_target", open_closed(0, 0.1)), ph.overlap_target);
    set_if(p.number("stretch_target", open_closed(0, 1)), ph.stretch_target);
    set_if(p.number("stiffness_window", gt(0)), ph.stiffness_window);
    set_if(p.number("contact_relaxation_time", finite()), ph.contact_relaxation_time);
}

// The feedback adjusts at output states, so its window holds at least one of them; the default
// window grows to a longer output interval.
void check_stiffness_window(const Context& ctx, Scene& s)
{
    if (s.physics.stiffness_window >= s.output.interval - 1e-12) return;
    const Section p(ctx, ctx.root.get_as<toml::table>("physics"), "physics");
    if (!p.has("stiffness_window")) {
        s.physics.stiffness_window = s.output.interval;
        return;
    }
    if (kn_feedback(s))
        p.out_of_range("stiffness_window",
                       "stiffness_window >= output.interval (" + model::shortest_text(s.output.interval) + ")");
}

// Stage ends are output times, so each stage's last row is its end state.
void check_stage_strains(const Context& ctx, const Scene& s)
{
    const toml::array* list = nullptr;
    if (const auto* run = ctx.root.get_as<toml::table>("run")) list = run->get_as<toml::array>("stage");
    for (std::size_t k = 0; k < s.stages.size(); ++k) {
        const double outputs = s.stages[k].strain / s.output.interval;
        if (std::fabs(outputs - std::round(outputs)) <= 1e-9 * std::max(1.0, outputs)) continue;
        const std::string path = "run.stage[" + std::to_string(k + 1) + "]";
        const auto* table = list ? list->get(k)->as_table() : nullptr;
        const auto* node = table ? table->get("strain") : nullptr;
        ctx.fail(path, node ? &node->source() : nullptr,
                 path + ".strain = " + model::shortest_text(s.stages[k].strain) +
                     " is not allowed; expected a whole number of output.interval (" +
                     model::shortest_text(s.output.interval) + ")");
    }
}

void read_numerics(const Context& ctx, Scene& s)
{
    const Section n(ctx, ctx.root.get_as<toml::table>("numerics"), "numerics");
    auto& nu = s.numerics;
    n.allow({"integrator", "contact_integrator", "spring_dt_bound", "stick_slip_iterations", "disp_max", "dt_min", "dt_max", "fixed_dt", "skin", "threads", "ordering", "solver",
             "solver_tolerance", "refactor_iterations", "switch_iterations", "elide", "max_overlap"});
    set_if(n.choice("integrator", integrator_names), nu.integrator);
    set_if(n.choice("contact_integrator", contact_integrator_names), nu.contact_integrator);
    if (const auto* b = n.node("spring_dt_bound"); b && b->as_string()) {
        if (b->as_string()->get() != "auto")
            n.fail("spring_dt_bound", "numerics.spring_dt_bound = " + render(*b) +
                                          " is not allowed; expected \"auto\" or a number in [0, 1000] (0: no bound)");
        nu.spring_dt_bound.reset();
    } else {
        nu.spring_dt_bound = n.number("spring_dt_bound", closed(0, 1000));
    }
    if (const auto k = n.integer("stick_slip_iterations", {0, 50})) nu.stick_slip_iterations = static_cast<int>(*k);
    set_if(n.number("disp_max", open_closed(0, 0.1)), nu.disp_max);
    set_if(n.number("dt_min", ge(0)), nu.dt_min);
    set_if(n.number("dt_max", ge(0)), nu.dt_max);
    if (nu.dt_min > 0 && nu.dt_max > 0 && nu.dt_min > nu.dt_max)
        n.out_of_range("dt_min", "dt_min <= dt_max (" + model::shortest_text(nu.dt_max) + ")");
    nu.fixed_dt = n.number("fixed_dt", gt(0));
    set_if(n.number("skin", open_closed(0, 2)), nu.skin);
    if (const auto t = n.integer("threads", {0, 4096})) nu.threads = static_cast<int>(*t);
    set_if(n.choice("ordering", ordering_names), nu.ordering);
    set_if(n.choice("solver", solver_names), nu.solver);
    set_if(n.number("solver_tolerance", open_closed(0, 1e-3)), nu.solver_tolerance);
    if (const auto k = n.integer("refactor_iterations", {1, 1000})) nu.refactor_iterations = static_cast<int>(*k);
    if (const auto* k = n.node("switch_iterations"); k && k->as_string()) {
        if (k->as_string()->get() != "auto")
            n.fail("switch_iterations", "numerics.switch_iterations = " + render(*k) +
                                            " is not allowed; expected \"auto\" or an integer in [1, 5000]");
        nu.switch_iterations = 0;
    } else if (const auto i = n.integer("switch_iterations", {1, 5000})) {
        nu.switch_iterations = static_cast<int>(*i);
    }
    set_if(n.boolean("elide"), nu.elide);
    set_if(n.number("max_overlap", open_closed(0, 1)), nu.max_overlap);

    // Brownian forces (physics.md 16): the predictor-corrector's second solve with the same thermal
    // force gives the drift kT div(R^-1); Euler has none.  The covariance 2 kT R / dt is that of the
    // resistance alone, which implicit springs would stiffen in the solve: the springs are explicit.
    if (s.physics.brownian) {
        if (nu.integrator == model::Integrator::euler)
            n.fail("integrator", "numerics.integrator = \"euler\" has no Brownian drift; physics.brownian = true "
                                 "needs \"predictor-corrector\"");
        if (s.physics.contacts && n.has("contact_integrator") &&
            nu.contact_integrator == model::ContactIntegrator::implicit_springs)
            n.fail("contact_integrator", "numerics.contact_integrator = \"implicit\" is not allowed with "
                                         "physics.brownian = true; expected \"explicit\"");
        nu.contact_integrator = model::ContactIntegrator::explicit_springs;
        // The displacement rule would see the thermal velocities, whose displacement over a step
        // goes as sqrt(dt): it would shrink the step without end.
        if (!nu.fixed_dt)
            n.fail("fixed_dt", "physics.brownian = true needs numerics.fixed_dt (the step in strain, chosen by a "
                               "convergence study): the displacement rule would follow the thermal velocities");
    }
}

void read_output(const Context& ctx, Scene& s)
{
    const Section o(ctx, ctx.root.get_as<toml::table>("output"), "output");
    auto& out = s.output;
    o.allow({"dir", "interval", "snapshot_interval", "gsd", "transient", "overwrite", "microstructure", "gr_bin",
             "gr_range", "checkpoint_interval"});
    set_if(o.text("dir", "the run folder"), out.dir);
    set_if(o.number("interval", gt(0)), out.interval);
    set_if(o.number("snapshot_interval", ge(0)), out.snapshot_interval);
    set_if(o.boolean("gsd"), out.gsd);
    if (out.gsd && out.snapshot_interval == 0)
        o.fail("gsd", "output.gsd = true writes the snapshots; expected output.snapshot_interval > 0");
    out.transient = o.number("transient", ge(0));
    if (out.transient && *out.transient >= s.strain)
        o.out_of_range("transient", "0 <= transient < strain (" + model::shortest_text(s.strain) + ")");
    set_if(o.boolean("overwrite"), out.overwrite);
    set_if(o.boolean("microstructure"), out.microstructure);
    set_if(o.number("gr_bin", open_closed(0, 1)), out.gr_bin);
    set_if(o.number("gr_range", open_closed(0, 50)), out.gr_range);
    if (out.gr_bin > out.gr_range) o.out_of_range("gr_bin", "gr_bin <= gr_range (" + model::shortest_text(out.gr_range) + ")");
    set_if(o.number("checkpoint_interval", ge(0)), out.checkpoint_interval);
}

Scene validate(const Context& ctx)
{
    static const std::vector<std::string_view> tables{"run", "particles", "physics", "numerics", "output"};
    // Unknown top-level entries, first in file order.
    const toml::key* first = nullptr;
    auto line = [&](const toml::key& k) {
        return ctx.override_of(std::string(k.str())) || k.source().begin.line == 0 ? std::numeric_limits<std::uint32_t>::max()
                                                                      : k.source().begin.line;
    };
    for (const auto& [k, v] : ctx.root) {
        if (std::find(tables.begin(), tables.end(), k.str()) != tables.end()) {
            if (!v.is_table())
                ctx.fail(std::string(k.str()), &v.source(),
                         std::string(k.str()) + " has type " + type_and_value(v) + "; expected a table");
            continue;
        }
        if (!first || line(k) < line(*first)) first = &k;
    }
    if (first) {
        const std::string name(first->str());
        const bool is_table = ctx.root.get(name)->is_table();
        ctx.fail(name, &first->source(),
                 (is_table ? "unknown table [" + name + "]" : "unknown key " + name)
                     + " (allowed tables: " + join(tables) + ")");
    }

    Scene s;
    s.source = ctx.source;
    read_run(ctx, s);
    read_particles(ctx, s);
    read_physics(ctx, s);
    read_numerics(ctx, s);
    read_output(ctx, s);
    check_stiffness_window(ctx, s);
    check_stage_strains(ctx, s);
    return s;
}

Scene parse(const std::string& text, const std::string& source, std::optional<std::filesystem::path> base,
            const std::vector<std::string>& overrides)
{
    Context ctx;
    ctx.source = source.empty() ? "<scene>" : source;
    ctx.base = std::move(base);
    if (const auto problem = find_toml_text_problem(text))
        throw model::Error(ctx.source + ":" + std::to_string(problem->line) + ": TOML syntax error: " + problem->message);
    try {
        ctx.root = toml::parse(text, ctx.source);
    } catch (const toml::parse_error& e) {
        const auto l = e.source().begin.line;
        throw model::Error(ctx.source + (l > 0 ? ":" + std::to_string(l) : std::string{})
                    + ": TOML syntax error: " + std::string(e.description()));
    }
    for (const auto& o : overrides) apply_override(ctx, o);
    return validate(ctx);
}

// ---------------------------------------------------------------- writing

std::string float_text(double x)
{
    return float_literal(model::shortest_text(x));
}

}  // namespace

Scene parse_scene_text(const std::string& text, const std::string& source,
                       const std::vector<std::string>& overrides)
{
    return parse(text, source, std::nullopt, overrides);
}

Scene parse_scene_file(const std::string& path, const std::vector<std::string>& overrides)
{
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw model::Error(path + ": cannot read the scene file (it is a directory)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw model::Error(path + ": cannot read the scene file (" + std::strerror(errno) + ")");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw model::Error(path + ": cannot read the scene file (read error)");
    return parse(text.str(), path, std::filesystem::path(path).parent_path(), overrides);
}

const std::string& default_scene_text()
{
    // Keep scenes/default.toml byte-identical (a test compares them).
    static const std::string text = R"(# default.toml: the default job, a quick simple-shear run above the thickening rate.
# Every key not given here takes its default; scenes/shear.toml lists them all.

[run]
flow = "shear"
rate = 0.02        # eps_dot / eps_dot0
strain = 1.0

[particles.generator]
n = 200
phi = 0.54
aspect = [5, 5, 2] # a 5:5:1 box would be thinner than a few diameters at this N
seed = 1

[output]
dir = "runs/default"
)";
    return text;
}

std::string stiffness_feedback_lines(const PhysicsSpec& p)
{
    std::ostringstream o;
    o << "auto_stiffness = " << toml_quoted(name_of(auto_stiffness_names, p.auto_stiffness)) << "\n";
    o << "overlap_target = " << float_text(p.overlap_target) << "\n";
    o << "stretch_target = " << float_text(p.stretch_target) << "\n";
    o << "stiffness_window = " << float_text(p.stiffness_window) << "\n";
    return o.str();
}

std::string scene_to_toml(const Scene& s)
{
    std::string source = s.source;
    std::replace_if(source.begin(), source.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
    std::ostringstream o;
    o << "# Resolved scene (from " << source << "): every key, defaults included.\n";
    auto str = [](std::string_view v) { return toml_quoted(v); };
    auto boolean = [](bool b) { return b ? "true" : "false"; };

    o << "\n[run]\n";
    o << "flow = " << str(name_of(flow_names, s.flow)) << "\n";
    if (s.stages.empty()) {
        if (s.control == model::Control::stress)
            o << "control = \"stress\"\nstress = " << float_text(s.stress) << "\n";
        else
            o << "rate = " << float_text(s.rate) << "\n";
        o << "strain = " << float_text(s.strain) << "\n";
    }
    if (s.flow == model::FlowType::mixed) o << "beta3 = " << float_text(s.beta3) << "\n";
    for (const Stage& st : s.stages) {
        o << "\n[[run.stage]]\n";
        o << (st.control == model::Control::stress ? "stress = " : "rate = ") << float_text(st.value) << "\n";
        o << "strain = " << float_text(st.strain) << "\n";
        if (st.transient) o << "transient = " << float_text(*st.transient) << "\n";
    }

    o << "\n[particles]\n";
    if (s.particles.config) o << "config = " << str(*s.particles.config) << "\n";
    if (const auto& g = s.particles.generator) {
        o << "\n[particles.generator]\n";
        o << "n = " << g->n << "\n";
        o << "phi = " << float_text(g->phi) << "\n";
        o << "size_ratio = " << float_text(g->size_ratio) << "\n";
        o << "large_volume_fraction = " << float_text(g->large_volume_fraction) << "\n";
        o << "aspect = [" << float_text(g->aspect[0]) << ", " << float_text(g->aspect[1]) << ", "
          << float_text(g->aspect[2]) << "]\n";
        o << "seed = " << g->seed << "\n";
    }

    const auto& p = s.physics;
    o << "\n[physics]\n";
    o << "lubrication = " << str(name_of(lubrication_names, p.lubrication)) << "\n";
    o << "lub_regularisation = " << float_text(p.lub_regularisation) << "\n";
    o << "lub_max_gap = " << float_text(p.lub_max_gap) << "\n";
    o << "lub_cutoff = " << str(name_of(cutoff_choices, p.lub_cutoff)) << "\n";
    o << "drag = " << float_text(p.drag) << "\n";
    o << "repulsion = " << boolean(p.repulsion) << "\n";
    o << "repulsion_length = " << float_text(p.repulsion_length) << "\n";
    o << "repulsion_prefactor = " << str(name_of(prefactor_names, p.repulsion_prefactor)) << "\n";
    o << "contacts = " << boolean(p.contacts) << "\n";
    o << "mu_static = " << float_text(p.mu_static) << "\n";
    o << "mu_dynamic = " << float_text(p.mu_dynamic) << "\n";
    o << "friction = " << str(name_of(friction_names, p.friction)) << "\n";
    o << "critical_load = " << float_text(p.critical_load) << "\n";
    o << "max_tangential_force = " << float_text(p.max_tangential_force) << "\n";
    o << "cohesion = " << float_text(p.cohesion) << "\n";
    o << "mu_rolling = " << float_text(p.mu_rolling) << "\n";
    o << "kr = " << (p.kr ? float_text(*p.kr) : str("kt")) << "\n";
    o << "mu_twisting = " << float_text(p.mu_twisting) << "\n";
    o << "kw = " << (p.kw ? float_text(*p.kw) : str("kt")) << "\n";
    o << "brownian = " << boolean(p.brownian) << "\n";
    o << "brownian_seed = " << p.brownian_seed << "\n";
    o << "repulsion_strength = " << float_text(p.repulsion_strength) << "\n";
    if (p.stiffness_table) o << "# kn, kt from the stiffness table " << *p.stiffness_table << "\n";
    o << "kn = " << (p.kn ? float_text(*p.kn) : str("auto")) << "\n";
    if (p.kt) o << "kt = " << float_text(*p.kt) << "\n";
    o << stiffness_feedback_lines(p);
    o << "contact_relaxation_time = " << float_text(p.contact_relaxation_time) << "\n";

    const auto& n = s.numerics;
    o << "\n[numerics]\n";
    o << "integrator = " << str(name_of(integrator_names, n.integrator)) << "\n";
    o << "contact_integrator = " << str(name_of(contact_integrator_names, n.contact_integrator)) << "\n";
    o << "spring_dt_bound = " << (n.spring_dt_bound ? float_text(*n.spring_dt_bound) : str("auto")) << "\n";
    o << "stick_slip_iterations = " << n.stick_slip_iterations << "\n";
    o << "disp_max = " << float_text(n.disp_max) << "\n";
    o << "dt_min = " << float_text(n.dt_min) << "\n";
    o << "dt_max = " << float_text(n.dt_max) << "\n";
    if (n.fixed_dt) o << "fixed_dt = " << float_text(*n.fixed_dt) << "\n";
    o << "skin = " << float_text(n.skin) << "\n";
    o << "threads = " << n.threads << "\n";
    o << "ordering = " << str(name_of(ordering_names, n.ordering)) << "\n";
    o << "solver = " << str(name_of(solver_names, n.solver)) << "\n";
    o << "solver_tolerance = " << float_text(n.solver_tolerance) << "\n";
    o << "refactor_iterations = " << n.refactor_iterations << "\n";
    o << "switch_iterations = " << (n.switch_iterations > 0 ? std::to_string(n.switch_iterations) : str("auto")) << "\n";
    o << "elide = " << (n.elide ? "true" : "false") << "\n";
    o << "max_overlap = " << float_text(n.max_overlap) << "\n";

    const auto& out = s.output;
    o << "\n[output]\n";
    o << "dir = " << str(out.dir) << "\n";
    o << "interval = " << float_text(out.interval) << "\n";
    o << "snapshot_interval = " << float_text(out.snapshot_interval) << "\n";
    o << "gsd = " << boolean(out.gsd) << "\n";
    if (out.transient) o << "transient = " << float_text(*out.transient) << "\n";
    o << "overwrite = " << boolean(out.overwrite) << "\n";
    o << "microstructure = " << boolean(out.microstructure) << "\n";
    o << "gr_bin = " << float_text(out.gr_bin) << "\n";
    o << "gr_range = " << float_text(out.gr_range) << "\n";
    o << "checkpoint_interval = " << float_text(out.checkpoint_interval) << "\n";
    return o.str();
}

}  // namespace io
