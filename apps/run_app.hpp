// run_app.hpp: the shared main of suspflow-shear and suspflow-extension: CLI -> Scene -> Run.
#pragma once

#include "engine/io/scene.hpp"

namespace apps {

// Parses the command line, runs the scene with the flow of the binary, prints the result.
// Returns the process exit status (0 success, 2 bad input, 3 run failure).
int run_flow_app(model::FlowType flow, const char* program_name, int argc, char** argv);

}  // namespace apps
