// toml_text_check.hpp: a pre-pass over TOML text for what toml++ 3.3 mishandles, so that
// such text gets a syntax error instead of reaching the parser (used by scene_parser.cpp).
// toml++ 3.3 reaches __builtin_unreachable (undefined behaviour) on a character in
// U+00A1..U+049F outside strings and comments ("\u0424 = 1": a hole in its whitespace
// table).  Valid TOML has non-ASCII only in strings and comments, so nothing valid is refused.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace io {

struct TomlTextProblem {
    std::size_t line;     // 1-based
    std::string message;  // "byte 0xd0 outside a string or comment; ..."
};

// The first problem in `text`, or nullopt; the text is not otherwise checked.
std::optional<TomlTextProblem> find_toml_text_problem(std::string_view text);

}  // namespace io
