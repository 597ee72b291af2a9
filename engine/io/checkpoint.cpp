#include "engine/io/checkpoint.hpp"

#include "engine/io/binary_stream.hpp"
#include "engine/io/checkpoint_layout.hpp"
#include "engine/model/cell_geometry.hpp"
#include "engine/model/number_text.hpp"
#include "engine/io/file_io.hpp"
#include "engine/io/run_configuration.hpp"
#include "engine/io/scene_parser.hpp"
#include "engine/model/units.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace io {

namespace fs = std::filesystem;

namespace {

constexpr char magic[8] = {'S', 'U', 'S', 'P', 'C', 'K', 'P', 'T'};
constexpr std::size_t header_size = 48;
using checkpoint_layout::max_entries;

// The scene text without its comment lines: the header names the file the scene came from,
// and the same scene read from another path (the run folder's copy, say) is the same run.
// Version-1 checkpoints stored the header; it is dropped from theirs before comparing.
std::string without_comment_lines(const std::string& text)
{
    std::istringstream in(text);
    std::string line, out;
    while (std::getline(in, line))
        if (line.empty() || line[0] != '#') out += line + "\n";
    return out;
}

// The scene text without its [numerics] table (a retuned resume compares the rest).
std::string without_numerics(const std::string& text)
{
    std::istringstream in(text);
    std::string line, out;
    bool skipping = false;
    while (std::getline(in, line)) {
        if (!line.empty() && line[0] == '[') skipping = line == "[numerics]";
        if (!skipping) out += line + "\n";
    }
    return out;
}

// The first line where two scene texts differ, for the mismatch message.
std::string first_difference(const std::string& a, const std::string& b)
{
    std::istringstream sa(a), sb(b);
    std::string la, lb;
    while (true) {
        const bool ga = static_cast<bool>(std::getline(sa, la)), gb = static_cast<bool>(std::getline(sb, lb));
        if (!ga && !gb) return "?";
        if (!ga || !gb || la != lb) return "checkpoint has '" + (ga ? la : std::string("(end)")) + "', scene has '" +
                                           (gb ? lb : std::string("(end)")) + "'";
    }
}

}  // namespace

namespace {

// `lines` inserted after the line that starts at the first "\n<anchor>" of a scene key.
std::string with_lines_after(const std::string& key, const std::string& anchor, const std::string& lines)
{
    const std::size_t at = key.find("\n" + anchor);
    if (at == std::string::npos) return key;
    const std::size_t end = key.find('\n', at + 1);
    std::string out = key;
    out.insert(end == std::string::npos ? out.size() : end, "\n" + lines);
    return out;
}

// The scene of a checkpoint from a build without numerics.contact_integrator: explicit springs
// without a spring bound on dt, the only kind that build had.
std::string with_contact_integrator(const std::string& key)
{
    if (key.find("\ncontact_integrator = ") != std::string::npos) return key;
    return with_lines_after(key, "integrator = ", "contact_integrator = \"explicit\"\nspring_dt_bound = 0.0");
}

// The scene of a checkpoint from a build without numerics.stick_slip_iterations: no iteration,
// the step that build took.
std::string with_stick_slip_iterations(const std::string& key)
{
    if (key.find("\nstick_slip_iterations = ") != std::string::npos) return key;
    return with_lines_after(key, "spring_dt_bound = ", "stick_slip_iterations = 0");
}

// The scene of a checkpoint from a build without physics.friction: the Coulomb law, the only one
// that build had.
std::string with_friction_law(const std::string& key)
{
    if (key.find("\nfriction = ") != std::string::npos) return key;
    return with_lines_after(key, "mu_dynamic = ",
                            "friction = \"coulomb\"\ncritical_load = 1.0\nmax_tangential_force = 1.0\ncohesion = 0.0");
}

// The scene of a checkpoint from a build without physics.lub_cutoff, which had the sharp cutoff
// only: "auto" where that means sharp (no Brownian forces), else "sharp" itself.
std::string with_lub_cutoff(const std::string& key)
{
    if (key.find("\nlub_cutoff = ") != std::string::npos) return key;
    const bool brownian = key.find("\nbrownian = true") != std::string::npos;
    return with_lines_after(key, "lub_max_gap = ", brownian ? "lub_cutoff = \"sharp\"" : "lub_cutoff = \"auto\"");
}

// The scene of a checkpoint from a build without rolling and twisting resistance: none.
std::string with_rolling(const std::string& key)
{
    if (key.find("\nmu_rolling = ") != std::string::npos) return key;
    return with_lines_after(key, "cohesion = ", "mu_rolling = 0.0\nkr = \"kt\"\nmu_twisting = 0.0\nkw = \"kt\"");
}

// The scene of a checkpoint from a build without Brownian forces: none, at the defaults.
std::string with_brownian(const std::string& key)
{
    if (key.find("\nbrownian = ") != std::string::npos) return key;
    return with_lines_after(key, "cohesion = ", "brownian = false\nbrownian_seed = 1\nrepulsion_strength = 1.0");
}

// The scene of a checkpoint from a build without output.gsd, which had no GSD output.
std::string with_gsd(const std::string& key)
{
    if (key.find("\ngsd = ") != std::string::npos) return key;
    return with_lines_after(key, "snapshot_interval = ", "gsd = false");
}

// The scene of a checkpoint from a build without the stiffness feedback: kn = "auto" was the
// rate rule there, so the key reads auto_stiffness = "rate" (a resume passes that setting).
std::string with_auto_stiffness(const std::string& key)
{
    if (key.find("\nauto_stiffness = ") != std::string::npos) return key;
    PhysicsSpec defaults;
    if (key.find("\nkn = \"auto\"") != std::string::npos) defaults.auto_stiffness = model::AutoStiffness::rate;
    std::string lines = stiffness_feedback_lines(defaults);
    lines.pop_back();   // its last newline
    return with_lines_after(key, key.find("\nkt = ") != std::string::npos ? "kt = " : "kn = ", lines);
}

// The configuration line of a scene key as the run folder's copy names it: the particles of a
// resumed run come from the checkpoint, and the file they started from lies in the run folder
// under one name, wherever the scene that started the run pointed.
std::string with_run_folder_configuration(const std::string& key)
{
    const std::size_t at = key.find("\nconfig = ");
    if (at == std::string::npos) return key;
    const std::size_t end = key.find('\n', at + 1);
    std::string out = key;
    out.replace(at + 1, (end == std::string::npos ? out.size() : end) - at - 1,
                std::string("config = \"") + run_configuration_name + "\"");
    return out;
}

// Keys written before scene files took each number's shortest text (they wrote 0.54 as
// 0.54000000000000004): every float outside a string read and written shortest again.
std::string with_shortest_numbers(const std::string& key)
{
    std::string out;
    out.reserve(key.size());
    bool in_string = false;
    for (std::size_t k = 0; k < key.size();) {
        const char c = key[k];
        const bool starts_number = !in_string && (std::isdigit(static_cast<unsigned char>(c)) ||
                                                  (c == '-' && k + 1 < key.size() && std::isdigit(static_cast<unsigned char>(key[k + 1])))) &&
                                   (k == 0 || !(std::isalnum(static_cast<unsigned char>(key[k - 1])) || key[k - 1] == '_' || key[k - 1] == '.'));
        if (!starts_number) {
            if (c == '"') in_string = !in_string;
            out += c;
            ++k;
            continue;
        }
        std::size_t end = k + 1;
        while (end < key.size() && (std::isdigit(static_cast<unsigned char>(key[end])) || std::strchr(".eE+-", key[end]) != nullptr)) ++end;
        const std::string token = key.substr(k, end - k);
        if (token.find_first_of(".eE") == std::string::npos) {
            out += token;
        } else {
            std::string text = model::shortest_text(std::strtod(token.c_str(), nullptr));
            if (text.find_first_of(".eEni") == std::string::npos) text += ".0";
            out += text;
        }
        k = end;
    }
    return out;
}

}  // namespace

std::string checkpoint_scene_key(const Scene& scene)
{
    Scene s = scene;
    if (s.particles.config) s.particles.config = run_configuration_name;
    s.output.dir = "";
    s.output.overwrite = false;
    s.numerics.threads = 0;
    s.output.checkpoint_interval = 0;
    return without_comment_lines(scene_to_toml(s));
}

void serialize_checkpoint(const components::World& world, const LoopState& loop, const std::string& scene_key, std::string& out)
{
    out.clear();
    BinaryWriter w(out);
    out.append(magic, sizeof magic);
    w.put(checkpoint_format_version);
    w.put<std::uint32_t>(0);
    w.put<std::uint64_t>(world.particles.size());
    w.put<std::uint64_t>(world.pairs.size());
    w.put<std::uint64_t>(0);   // payload size and checksum, filled in below
    w.put<std::uint64_t>(0);
    w.tag("SCEN");
    w.put(scene_key);
    checkpoint_layout::Saver ar(w, checkpoint_format_version);
    checkpoint_layout::world_sections(ar, world, {world.particles.size(), world.pairs.size()});
    checkpoint_layout::loop_section(ar, loop, {});
    w.tag("END.");
    const std::uint64_t size = out.size() - header_size;
    const std::uint64_t checksum = fnv1a64(out.data() + header_size, size);
    std::memcpy(out.data() + 32, &size, 8);
    std::memcpy(out.data() + 40, &checksum, 8);
}

std::string serialize_checkpoint(const components::World& world, const LoopState& loop, const std::string& scene_key)
{
    std::string out;
    serialize_checkpoint(world, loop, scene_key, out);
    return out;
}

namespace {

struct Verified {
    std::uint64_t n = 0, n_pairs = 0;
    std::uint32_t version = 0;
    const char* payload = nullptr;
    std::size_t size = 0;
};

// The header's checks: magic, version, sizes, checksum of the payload.
Verified verify(const std::string& bytes, const std::string& source)
{
    BinaryReader head(bytes.data(), std::min(bytes.size(), header_size), source);
    head.section("header");
    if (bytes.size() < header_size || std::memcmp(bytes.data(), magic, sizeof magic) != 0)
        head.fail("not a suspflow checkpoint: wrong magic or shorter than the header");
    for (std::size_t k = 0; k < sizeof magic; ++k) head.get<char>();
    const auto version = head.get<std::uint32_t>();
    if (version < oldest_checkpoint_format_version || version > checkpoint_format_version)
        head.fail("format version " + std::to_string(version) + "; this build reads versions " +
                  std::to_string(oldest_checkpoint_format_version) + " to " + std::to_string(checkpoint_format_version));
    head.get<std::uint32_t>();
    Verified v;
    v.version = version;
    v.n = head.get<std::uint64_t>();
    v.n_pairs = head.get<std::uint64_t>();
    const auto payload_size = head.get<std::uint64_t>(), checksum = head.get<std::uint64_t>();
    if (payload_size != bytes.size() - header_size)
        head.fail("payload of " + std::to_string(bytes.size() - header_size) + " bytes where the header says " +
                  std::to_string(payload_size) + " (truncated file?)");
    v.payload = bytes.data() + header_size;
    v.size = payload_size;
    if (fnv1a64(v.payload, v.size) != checksum) head.fail("checksum mismatch: the file is corrupted");
    if (v.n < 2 || v.n > max_entries || v.n_pairs > max_entries) head.fail("sizes " + std::to_string(v.n) + " particles");
    return v;
}

std::string read_whole(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) return {};
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Calls `use(bytes, path)` on checkpoint.bin, then on checkpoint.prev.bin if the first is
// missing or `use` throws a damage error; returns the path used.
template <class Use>
std::string with_loadable_checkpoint(const std::string& dir, Use use)
{
    std::string errors;
    for (const std::string name : {"checkpoint.bin", "checkpoint.prev.bin"}) {
        const std::string path = dir + "/" + name;
        if (!fs::exists(path)) {
            errors += (errors.empty() ? "" : "; ") + path + ": missing";
            continue;
        }
        try {
            use(read_whole(path), path);
            return path;
        } catch (const model::SceneMismatch&) {
            throw;   // not damage: the previous checkpoint belongs to the same run
        } catch (const model::Error& e) {
            errors += (errors.empty() ? "" : "; ") + std::string(e.what());
        }
    }
    throw model::Error("no checkpoint in " + dir + " loads: " + errors);
}

}  // namespace

void parse_checkpoint(const std::string& bytes, const std::string& source, const std::string& scene_key, components::World& world,
                      LoopState& loop, bool numerics_may_differ)
{
    const Verified v = verify(bytes, source);
    BinaryReader r(v.payload, v.size, source);
    r.expect_tag("SCEN");
    std::string stored =
        with_lub_cutoff(with_shortest_numbers(with_gsd(with_run_folder_configuration(with_rolling(with_brownian(with_friction_law(
            with_auto_stiffness(with_stick_slip_iterations(with_contact_integrator(without_comment_lines(r.get_string())))))))))));
    std::string wanted = without_comment_lines(scene_key);
    if (numerics_may_differ) {
        stored = without_numerics(stored);
        wanted = without_numerics(wanted);
    }
    if (stored != wanted)
        throw model::SceneMismatch(source + ": written for another scene (" + first_difference(stored, wanted) +
                    "); resume with the scene of that run or start a new run folder");
    checkpoint_layout::Loader ar(r, v.version);
    checkpoint_layout::world_sections(ar, world, {v.n, v.n_pairs});
    checkpoint_layout::loop_section(ar, loop, {world.stiffness, world.control.rate});
    r.expect_tag("END.");
    if (!r.done()) r.fail("bytes after the end marker");
}

Configuration checkpoint_configuration_of(const std::string& bytes, const std::string& source)
{
    Configuration config;
    const Verified v = verify(bytes, source);
    BinaryReader r(v.payload, v.size, source);
    r.expect_tag("SCEN");
    r.get_string();
    checkpoint_layout::Loader ar(r, v.version);
    components::World scratch;
    checkpoint_layout::configuration_sections(ar, scratch, {v.n, v.n_pairs});
    config.radius = scratch.particles.radius;
    config.lx = scratch.cell.lx;
    config.ly = scratch.cell.ly;
    config.lz = scratch.cell.lz;
    config.position.setZero(3, static_cast<Eigen::Index>(v.n));   // placeholders: the load overwrites them
    return config;
}

std::string checkpoint_scene_record_of(const std::string& bytes, const std::string& source)
{
    const Verified v = verify(bytes, source);
    BinaryReader r(v.payload, v.size, source);
    r.expect_tag("SCEN");
    return r.get_string();
}

std::string checkpoint_scene_record(const std::string& dir)
{
    std::string key;
    with_loadable_checkpoint(dir, [&](const std::string& bytes, const std::string& path) { key = checkpoint_scene_record_of(bytes, path); });
    return key;
}

Configuration checkpoint_configuration(const std::string& dir)
{
    Configuration config;
    with_loadable_checkpoint(dir, [&](const std::string& bytes, const std::string& path) { config = checkpoint_configuration_of(bytes, path); });
    return config;
}

void write_checkpoint(const std::string& dir, const std::string& bytes)
{
    const std::string path = dir + "/checkpoint.bin", tmp = path + ".tmp", prev = dir + "/checkpoint.prev.bin";
    write_durably(tmp, bytes);   // on failure the previous checkpoint stays as it was
    std::error_code ec;
    if (fs::exists(path, ec)) fs::rename(path, prev, ec);
    fs::rename(tmp, path, ec);
    if (ec) throw model::Error("cannot rename " + tmp + " to " + path + ": " + ec.message());
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
}

bool has_checkpoint(const std::string& dir)
{
    std::error_code ec;
    return fs::exists(dir + "/checkpoint.bin", ec) || fs::exists(dir + "/checkpoint.prev.bin", ec);
}

std::string load_checkpoint(const std::string& dir, const std::string& scene_key, components::World& world, LoopState& loop,
                            bool numerics_may_differ)
{
    return with_loadable_checkpoint(dir, [&](const std::string& bytes, const std::string& path) {
        components::World candidate = world;
        LoopState state;
        parse_checkpoint(bytes, path, scene_key, candidate, state, numerics_may_differ);
        world = std::move(candidate);
        loop = std::move(state);
    });
}

}  // namespace io
