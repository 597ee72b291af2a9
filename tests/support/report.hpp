// report.hpp: small helpers for tests that record measured figures (gtest RecordProperty).
#pragma once

#include "engine/io/scene.hpp"

#include <cstdio>
#include <string>

namespace test_support {

// Scientific notation for RecordProperty (std::to_string prints six fixed decimals).
inline std::string sci(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3e", v);
    return buf;
}

inline const char* flow_name(model::FlowType f) { return f == model::FlowType::shear ? "shear" : "extension"; }

}  // namespace test_support
