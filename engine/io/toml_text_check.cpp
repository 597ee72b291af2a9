// toml_text_check.cpp: a small TOML lexer (strings and comments only) that finds non-ASCII
// bytes outside them.  A quote opens a string only where a key or value may start (after
// '=', '[', '{', ',', a key's '.', or at the start of a line): toml++ scans a bare value such
// as 58.'x... character by character, so a quote inside it hides nothing.
#include "engine/io/toml_text_check.hpp"

#include <cstdio>

namespace io {
namespace {

// Length of the run of `q` starting at k.
std::size_t run_of(std::string_view text, std::size_t k, char q)
{
    std::size_t n = 0;
    while (k + n < text.size() && text[k + n] == q) ++n;
    return n;
}

}  // namespace

std::optional<TomlTextProblem> find_toml_text_problem(std::string_view text)
{
    enum class In { code, comment, basic, literal, multiline_basic, multiline_literal };
    In in = In::code;
    std::size_t line = 1;
    unsigned char prev = 0, before_prev = 0;  // the last two code characters; 0: line start
    for (std::size_t k = text.starts_with("\xEF\xBB\xBF") ? 3 : 0; k < text.size(); ++k) {
        const auto c = static_cast<unsigned char>(text[k]);
        if (c == '\n') {
            ++line;
            prev = before_prev = 0;
            if (in == In::comment || in == In::basic || in == In::literal) in = In::code;
            continue;
        }
        switch (in) {
        case In::comment: continue;
        case In::basic:
        case In::multiline_basic:
            if (c == '\\' && k + 1 < text.size() && text[k + 1] != '\n') {
                ++k;  // an escaped character, a quote included
            } else if (c == '"') {
                // A multi-line string ends at a run of 3 to 5 quotes (up to two belong to it).
                const std::size_t run = in == In::basic ? 1 : run_of(text, k, '"');
                if (in == In::basic || run >= 3) in = In::code;
                k += run - 1;
            }
            continue;
        case In::literal:
        case In::multiline_literal:
            if (c == '\'') {
                const std::size_t run = in == In::literal ? 1 : run_of(text, k, '\'');
                if (in == In::literal || run >= 3) in = In::code;
                k += run - 1;
            }
            continue;
        case In::code: break;
        }

        if (c == ' ' || c == '\t' || c == '\r') continue;
        const bool digit_before_dot = prev == '.' && before_prev >= '0' && before_prev <= '9';
        const bool token_start = (prev == 0 || prev == '=' || prev == '[' || prev == '{' || prev == ',' ||
                                  prev == '.') && !digit_before_dot;
        before_prev = prev;
        prev = c;
        if ((c == '"' || c == '\'') && token_start) {
            const bool triple = run_of(text, k, static_cast<char>(c)) >= 3;
            in = c == '"' ? (triple ? In::multiline_basic : In::basic) : (triple ? In::multiline_literal : In::literal);
            if (triple) k += 2;
        } else if (c == '#') {
            in = In::comment;
        } else if (c >= 0x80) {
            char byte[8];
            std::snprintf(byte, sizeof byte, "0x%02x", c);
            return TomlTextProblem{line, std::string("byte ") + byte +
                                             " outside a string or comment; expected ASCII there "
                                             "(non-ASCII text belongs in a quoted string)"};
        }
    }
    return std::nullopt;
}

}  // namespace io
