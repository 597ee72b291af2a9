// extension.hpp: a resume under a longer run.strain than its checkpoint's continues the run as a
// run made that long from the start would have gone on (docs/outputs.md, "Extending a run").
// A complete run keeps its end state as checkpoint.bin for this.  The averaging window stays the
// first run's (its output.transient, or half its strain): the microstructure and the summary's
// averages of the extended run are then those of a run of the longer strain with that transient.
#pragma once

#include "engine/io/scene.hpp"

#include <optional>
#include <string>

namespace simulation {

struct Continuation {
    std::string checkpoint_key;   // the key the checkpoint was written under
    double from_strain = 0;       // the strain the run was made for
};

// For a resume of `scene` in its run folder.  When the folder's checkpoint was written for
// another run.strain, sets the scene's output.transient to the first run's and returns the
// continuation; nothing when the strains agree or there is nothing to continue.  Throws
// model::Error (one line, naming the key) for a sequence of stages, another transient, and a
// complete run that keeps no end state.
std::optional<Continuation> continuation(io::Scene& scene);

}  // namespace simulation
