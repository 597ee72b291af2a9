// stiffness_table.hpp: contact stiffnesses per rate from a file (physics.stiffness_table), so a
// campaign fixes kn, kt at each point.  Format: '#' comments and blank lines, then one row per
// rate, "rate kn kt", three finite numbers > 0, rates strictly increasing.  Every error is one
// line "file:line: ...; expected ..." thrown as model::Error.
#pragma once

#include <string>
#include <vector>

namespace io {

struct StiffnessRow {
    double rate = 0, kn = 0, kt = 0;
};

std::vector<StiffnessRow> read_stiffness_table(const std::string& path);

// The row of `rate` (equal to 1e-9 relative); throws naming the file, the rate and the rates it has.
StiffnessRow stiffness_for_rate(const std::vector<StiffnessRow>& rows, double rate, const std::string& path);

}  // namespace io
