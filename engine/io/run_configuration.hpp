// run_configuration.hpp: a run folder holds the configuration file its particles came from,
// so `suspflow-* RUN/scene.toml` reproduces the run wherever the original file went.  The
// same rule holds for the apps and the campaign tool, since both start runs through it.
#pragma once

#include "engine/io/scene.hpp"

#include <string>

namespace io {

// The copy's name inside the run folder; the run folder's scene.toml names it relatively.
inline constexpr const char* run_configuration_name = "configuration.txt";

// For a scene read from a configuration file: copies the file's bytes into dir (atomically; a
// resumed run keeps the copy it has) and points scene at the copy.  A generated scene is left
// as it is.  Throws model::Error naming the file it cannot read or write.
void keep_configuration_in_run_folder(Scene& scene, const std::string& dir, bool resume);

// The scene as the run folder records it: a configuration inside dir is named relative to dir,
// where scene.toml lies and where the parser resolves it.
Scene scene_as_recorded_in(const Scene& scene, const std::string& dir);

}  // namespace io
