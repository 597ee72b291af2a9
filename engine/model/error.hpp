// error.hpp: the one error type that library code throws; apps catch it, print, exit non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace model {

struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// The state went bad (non-finite values, a failed factorisation, an overlap beyond the scene's
// limit): the run stops after saving its last good checkpoint; apps exit with status 4.
struct NumericalFailure : Error {
    using Error::Error;
};

// A checkpoint written for another scene: not damage (the previous checkpoint belongs to the
// same run), so a resume stops at it instead of falling back.
struct SceneMismatch : Error {
    using Error::Error;
};

}  // namespace model
