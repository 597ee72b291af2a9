// error.hpp: the one error type that library code throws; apps catch it, print, exit non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace engine {

struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

}  // namespace engine
