#include "engine/io/run_configuration.hpp"

#include "engine/model/error.hpp"
#include "engine/io/file_io.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace io {

namespace fs = std::filesystem;

namespace {

bool same_file(const fs::path& a, const fs::path& b)
{
    std::error_code ec;
    return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

}  // namespace

void keep_configuration_in_run_folder(Scene& scene, const std::string& dir, bool resume)
{
    if (!scene.particles.config) return;
    const fs::path source = *scene.particles.config, copy = fs::path(dir) / run_configuration_name;
    std::error_code ec;
    // A resumed run's particles come from its checkpoint; its copy, when it has one, stays.
    const bool keep_existing = resume && fs::exists(copy, ec);
    if (!keep_existing && !same_file(source, copy)) {
        if (resume && !fs::exists(source, ec)) return;   // nothing to copy; the checkpoint holds the particles
        write_file_atomically(copy.string(), file_bytes(source.string()));
    }
    scene.particles.config = copy.string();
}

Scene scene_as_recorded_in(const Scene& scene, const std::string& dir)
{
    Scene s = scene;
    if (s.particles.config) {
        const fs::path path = fs::path(*s.particles.config).lexically_normal();
        const fs::path inside = path.lexically_relative(fs::path(dir).lexically_normal());
        if (!inside.empty() && *inside.begin() != "..") s.particles.config = inside.string();
    }
    return s;
}

}  // namespace io
