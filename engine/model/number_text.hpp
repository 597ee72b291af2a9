// number_text.hpp: a number in messages and written files as the shortest text that reads back
// as the same double (0.54, not 0.54000000000000004).
#pragma once

#include <charconv>
#include <cmath>
#include <string>

namespace model {

// Plain digits from 1e-5 below 1e6 (500000, 0.0025), an exponent outside (1e-07, 1e+06).
inline std::string shortest_text(double x)
{
    if (std::isnan(x)) return "nan";
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    const double m = std::abs(x);
    const bool plain = m == 0 || (m >= 1e-5 && m < 1e6);
    char buf[48];
    const auto res = std::to_chars(buf, buf + sizeof buf, x, plain ? std::chars_format::fixed : std::chars_format::scientific);
    return std::string(buf, res.ptr);
}

}  // namespace model
