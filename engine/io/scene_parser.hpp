// scene_parser.hpp: TOML scenes -> validated io::Scene (design.md 7, style.md 9).
// Every error is one line "file:line: key = value is ...; expected ..." thrown as model::Error.
// Overrides are "dotted.key=value" strings applied before validation (apps' --set).
#pragma once

#include "engine/io/scene.hpp"

#include <string>
#include <vector>

namespace io {

Scene parse_scene_file(const std::string& path, const std::vector<std::string>& overrides = {});
Scene parse_scene_text(const std::string& text, const std::string& source,
                       const std::vector<std::string>& overrides = {});

// The embedded default scene (the README's main job).
const std::string& default_scene_text();

// The resolved scene as TOML (echoed into the run folder); parsing it gives the same Scene.
std::string scene_to_toml(const Scene& scene);
// The lines of [physics] for the stiffness feedback (physics.md 8.6), as scene_to_toml writes them.
std::string stiffness_feedback_lines(const PhysicsSpec& physics);

}  // namespace io
