// fuzz_scene.cpp: libFuzzer target for the scene parser (io/scene_parser.*), built by
// scripts/fuzz.sh.  The bytes are tried as a whole scene, as one --set override of the
// default scene, and split at NUL bytes into a scene plus overrides.  model::Error is the
// expected rejection; any other exception, a sanitizer report, a crash or a hang is a bug.
#include "engine/model/error.hpp"
#include "engine/io/scene_parser.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace {

void parse_or_reject(const std::string& text, const std::vector<std::string>& overrides)
{
    io::Scene scene;
    try {
        scene = io::parse_scene_text(text, "<fuzz>", overrides);
    } catch (const model::Error&) {
        return;
    }
    // A scene that parses must echo to TOML that parses back (the run folder's scene.toml):
    // an error here escapes and is reported as a crash.
    (void)io::parse_scene_text(io::scene_to_toml(scene), "<fuzz echo>");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    parse_or_reject(bytes, {});
    parse_or_reject(io::default_scene_text(), {bytes});

    std::vector<std::string> parts;
    std::size_t start = 0;
    for (std::size_t k = 0; k <= bytes.size(); ++k)
        if (k == bytes.size() || bytes[k] == '\0') {
            parts.push_back(bytes.substr(start, k - start));
            start = k + 1;
        }
    if (parts.size() > 1) {
        const std::string scene = parts.front();
        parts.erase(parts.begin());
        parse_or_reject(scene, parts);
    }
    return 0;
}
