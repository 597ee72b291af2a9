#include "engine/io/stiffness_table.hpp"

#include "engine/model/error.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace io {

namespace {

std::string shown(double x)
{
    std::ostringstream o;
    o << x;
    return o.str();
}

}  // namespace

std::vector<StiffnessRow> read_stiffness_table(const std::string& path)
{
    std::ifstream in(path);
    if (!in) throw model::Error(path + ": cannot read the stiffness table (physics.stiffness_table)");
    std::vector<StiffnessRow> rows;
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        const std::string where = path + ":" + std::to_string(number) + ": ";
        const auto hash = line.find('#');
        std::istringstream fields(line.substr(0, hash));
        std::vector<std::string> words;
        for (std::string w; fields >> w;) words.push_back(w);
        if (words.empty()) continue;
        if (words.size() != 3)
            throw model::Error(where + "\"" + line + "\" has " + std::to_string(words.size()) +
                        " fields; expected three numbers: rate kn kt");
        double v[3];
        const char* names[3] = {"rate", "kn", "kt"};
        for (int k = 0; k < 3; ++k) {
            std::size_t used = 0;
            bool ok = true;
            try {
                v[k] = std::stod(words[static_cast<std::size_t>(k)], &used);
            } catch (const std::exception&) {
                ok = false;
            }
            if (!ok || used != words[static_cast<std::size_t>(k)].size())
                throw model::Error(where + names[k] + " = " + words[static_cast<std::size_t>(k)] +
                            " is not a number; expected a finite number > 0");
            if (!std::isfinite(v[k]) || !(v[k] > 0))
                throw model::Error(where + names[k] + " = " + words[static_cast<std::size_t>(k)] +
                            " is out of range; expected a finite number > 0");
        }
        if (!rows.empty() && !(v[0] > rows.back().rate))
            throw model::Error(where + "rate = " + words[0] + " does not follow " + shown(rows.back().rate) +
                        "; expected rates in increasing order, each once");
        rows.push_back({v[0], v[1], v[2]});
    }
    if (rows.empty()) throw model::Error(path + ": the stiffness table has no rows; expected lines \"rate kn kt\"");
    return rows;
}

StiffnessRow stiffness_for_rate(const std::vector<StiffnessRow>& rows, double rate, const std::string& path)
{
    for (const auto& row : rows)
        if (std::fabs(row.rate - rate) <= 1e-9 * rate) return row;
    std::string have;
    for (const auto& row : rows) have += (have.empty() ? "" : ", ") + shown(row.rate);
    throw model::Error(path + ": no row for rate " + shown(rate) + "; the table has rates " + have);
}

}  // namespace io
