// fuzz_configuration.cpp: libFuzzer target for the configuration reader
// (io/configuration.*), built by scripts/fuzz.sh.  model::Error is the expected
// rejection; any other exception, a sanitizer report, a crash or a hang is a bug.
#include "engine/io/configuration.hpp"
#include "engine/model/error.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const io::Configuration c = io::parse_configuration_text(text, "<fuzz>");
        // What the reader accepts, the overlap measure must handle (finite, in the box).
        const double overlap = io::max_surface_overlap(c);
        if (!std::isfinite(overlap) || c.size() < 2) std::abort();
    } catch (const model::Error&) {
    }
    return 0;
}
