// scene_schema.hpp: every key of a scene in one table, with its type, its default, the range the
// parser accepts and one line of documentation.  The parser's allowed keys and ranges, the writer
// (scene_to_toml) and scenes/shear.toml are checked against it (tests/engine/io/scene_schema_test.cpp);
// `--help-scene` prints it.
#pragma once

#include <span>
#include <string>
#include <string_view>

namespace io {

struct SchemaKey {
    std::string_view key;            // dotted: section.key (run.stage.* for a stage's keys)
    std::string_view type;           // string, number, integer, boolean, array, or "number or \"auto\""
    std::string_view default_value;  // as TOML writes it; empty: required, unset or derived (see doc)
    std::string_view expected;       // what the parser says it expects when the value is refused
    std::string_view doc;
};

std::span<const SchemaKey> scene_schema();

// The table as text, one key a line grouped by section (`--help-scene`).
std::string scene_schema_text();

}  // namespace io
