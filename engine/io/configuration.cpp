// configuration.cpp: reading, validating and atomically writing the plain-text configuration
// format (engine/io/configuration.hpp).  Every rejection is one model::Error line naming the
// file, the line, the value and what was expected; particle indices count from 0.
#include "engine/io/configuration.hpp"

#include "engine/model/box_cell_list.hpp"
#include "engine/model/error.hpp"
#include "engine/model/number_text.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string_view>
#include <system_error>

#include <unistd.h>

namespace io {
namespace {

constexpr std::size_t max_particles = 10'000'000;
constexpr std::size_t max_line_length = 4096;
constexpr double box_tolerance = 1e-9;     // relative to the box edge
constexpr double max_box_edge = 1e6;       // keeps positions resolved to ~1e-10 a (doubles)
constexpr double radius_tolerance = 1e-9;  // on the smallest radius being 1

// A token from the file, quoted, with bytes outside printable ASCII escaped and the length
// capped so that a binary line cannot flood the message.
std::string quote_token(std::string_view s)
{
    std::string out = "\"";
    const std::size_t shown = std::min<std::size_t>(s.size(), 40);
    for (std::size_t k = 0; k < shown; ++k) {
        const auto c = static_cast<unsigned char>(s[k]);
        if (c >= 0x20 && c < 0x7f) {
            out += static_cast<char>(c);
        } else {
            char esc[8];
            std::snprintf(esc, sizeof esc, "\\x%02x", c);
            out += esc;
        }
    }
    if (shown < s.size()) out += "...";
    return out + "\"";
}

// "file:line", built only when a message needs it (not once per line of a large file).
std::string at(const std::string& path, std::size_t line)
{
    return path + ":" + std::to_string(line);
}

// Reads a stream line by line with a bound on the line length, so that a binary file without
// newlines is rejected instead of being slurped into memory.
class LineReader {
public:
    explicit LineReader(std::unique_ptr<std::istream> in) : in_(std::move(in)) {}
    std::size_t line_number() const { return line_; }

    // False at the end of the file; throws on an over-long line.
    bool next(std::string& line, const std::string& path)
    {
        line.clear();
        for (;;) {
            if (pos_ == len_) {
                in_->read(buf_.data(), static_cast<std::streamsize>(buf_.size()));
                len_ = static_cast<std::size_t>(in_->gcount());
                pos_ = 0;
                if (len_ == 0) {
                    if (line.empty() && !pending_) return false;
                    pending_ = false;
                    ++line_;
                    return true;
                }
            }
            pending_ = true;
            const char* begin = buf_.data() + pos_;
            const auto* nl = static_cast<const char*>(std::memchr(begin, '\n', len_ - pos_));
            const std::size_t take = nl ? static_cast<std::size_t>(nl - begin) : len_ - pos_;
            line.append(begin, take);
            pos_ += take;
            if (line.size() > max_line_length)
                throw model::Error(at(path, line_ + 1) + ": line longer than " +
                            std::to_string(max_line_length) +
                            " characters; expected a text configuration file");
            if (nl) {
                ++pos_;
                pending_ = false;
                ++line_;
                return true;
            }
        }
    }

private:
    std::unique_ptr<std::istream> in_;
    std::array<char, 1 << 16> buf_{};
    std::size_t pos_ = 0, len_ = 0, line_ = 0;
    bool pending_ = false;  // bytes of an unterminated last line have been read
};

// Splits on blanks (space, tab) and returns the count; only the first five tokens are kept
// (four fields plus one is enough to report extras).
std::size_t split(std::string_view line, std::array<std::string_view, 5>& tokens)
{
    std::size_t count = 0, k = 0;
    while (k < line.size()) {
        while (k < line.size() && (line[k] == ' ' || line[k] == '\t')) ++k;
        if (k == line.size()) break;
        const std::size_t start = k;
        while (k < line.size() && line[k] != ' ' && line[k] != '\t') ++k;
        if (count < tokens.size()) tokens[count] = line.substr(start, k - start);
        ++count;
    }
    return count;
}

// Parses one field with full checking; `field` names it in the message.
double parse_field(std::string_view token, std::string_view field, const std::string& path,
                   std::size_t line)
{
    std::string_view digits = token;
    // from_chars refuses an explicit '+', which strtod and humans accept.
    if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-' && digits[1] != '+')
        digits.remove_prefix(1);
    double value = 0;
    const auto res = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    const bool complete = res.ptr == digits.data() + digits.size();
    if (res.ec == std::errc() && complete && std::isfinite(value)) return value;

    const std::string head = at(path, line) + ": " + std::string(field) + " = ";
    if (res.ec == std::errc::invalid_argument)
        throw model::Error(head + quote_token(token) + " is not a number; expected a finite decimal number");
    if (res.ec == std::errc::result_out_of_range)
        throw model::Error(head + quote_token(token) +
                    " is out of the range of a double; expected a finite decimal number");
    if (!complete)
        throw model::Error(head + quote_token(token) + " is not a number (trailing " +
                    quote_token(std::string_view(res.ptr, digits.data() + digits.size() - res.ptr)) +
                    "); expected a finite decimal number");
    throw model::Error(head + std::string(token) + " is not finite; expected a finite decimal number");
}

// Rejects control bytes anywhere (binary junk); tabs are blanks.
void check_printable(std::string_view line, const std::string& path, std::size_t line_number)
{
    for (std::size_t k = 0; k < line.size(); ++k) {
        const auto c = static_cast<unsigned char>(line[k]);
        if ((c < 0x20 && c != '\t') || c == 0x7f) {
            char hex[8];
            std::snprintf(hex, sizeof hex, "0x%02x", c);
            throw model::Error(at(path, line_number) + ": non-printable byte " + hex + " at column " +
                        std::to_string(k + 1) + "; expected a text configuration file");
        }
    }
}

enum class LineKind { blank, comment, data };

// Strips a trailing '\r' (Windows line ends are harmless), rejects control bytes, and says
// what the line is: blank, a comment (first non-blank character '#') or data.
LineKind classify(std::string& line, const std::string& path, std::size_t line_number)
{
    if (!line.empty() && line.back() == '\r') line.pop_back();
    check_printable(line, path, line_number);
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos) return LineKind::blank;
    return line[first] == '#' ? LineKind::comment : LineKind::data;
}

// Visits every unordered pair i < j whose minimum-image distance is below `range` (and
// possibly some farther ones) as f(i, j, r).  Orthogonal periodic box, cells of at least
// `range`; boxes fewer than three cells across simply visit every cell along that axis.
template <class F>
void for_each_close_pair(const Configuration& c, double range, F&& f)
{
    const std::size_t n = c.size();
    const std::array<double, 3> box{c.lx, c.ly, c.lz};

    // Cells no smaller than the range, and no more cells than about 2N (sparse boxes).  A flat
    // or huge box can still give far more (floor(L / size) per axis, volume overflowing to
    // inf), so the size grows until the count is bounded: no allocation beyond O(N).
    const double volume = c.lx * c.ly * c.lz;
    double cell_size =
        std::max(range, std::cbrt(volume / (2.0 * static_cast<double>(std::max<std::size_t>(n, 1)))));
    auto cell_count = [&] {
        double count = 1;
        for (const double l : box) count *= std::max(1.0, std::floor(l / cell_size));
        return count;
    };
    while (cell_count() > 2.0 * static_cast<double>(n) + 27.0) cell_size *= 2;
    static_assert(!decltype(c.position)::IsRowMajor, "x, y, z of each particle in turn");
    const model::BoxCellList cells(box, std::span<const double>(c.position.data(), 3 * n), cell_size,
                            model::Binning::periodic, 1e6);

    for (std::size_t i = 0; i < n; ++i) {
        const auto ci = static_cast<Eigen::Index>(i);
        cells.for_each_candidate(i, [&](std::size_t j) {
            if (j <= i) return;
            double r2 = 0;
            for (int d = 0; d < 3; ++d) {
                double dx = c.position(d, static_cast<Eigen::Index>(j)) - c.position(d, ci);
                dx -= box[d] * std::nearbyint(dx / box[d]);
                r2 += dx * dx;
            }
            f(i, j, std::sqrt(r2));
        });
    }
}

}  // namespace

double max_surface_overlap(const Configuration& config)
{
    const double a_max = config.size() ? config.radius.maxCoeff() : 0.0;
    double deepest = -1.0;
    for_each_close_pair(config, 2.0 * a_max + 1.0, [&](std::size_t i, std::size_t j, double r) {
        const double overlap = config.radius(static_cast<Eigen::Index>(i)) +
                               config.radius(static_cast<Eigen::Index>(j)) - r;
        deepest = std::max(deepest, overlap);
    });
    return deepest;
}

namespace {

// Gives the text afresh for each of the two passes (the file, or a stream over a string).
using Opener = std::function<std::unique_ptr<std::istream>()>;

Configuration read_lines(const Opener& open, const std::string& path, double max_overlap)
{
    if (!(max_overlap >= 0) || !std::isfinite(max_overlap))
        throw model::Error(path + ": max_overlap = " + model::shortest_text(max_overlap) +
                    " is out of range; expected a finite max_overlap >= 0");

    // Pass 1: the structure (text only, line lengths) and the number of data lines, so that
    // a huge file is refused before anything is stored and the arrays are sized once.
    std::string line;
    std::size_t data_lines = 0;
    {
        LineReader reader(open());
        while (reader.next(line, path)) {
            if (classify(line, path, reader.line_number()) != LineKind::data) continue;
            if (++data_lines > max_particles + 1)
                throw model::Error(at(path, reader.line_number()) + ": more than " +
                            std::to_string(max_particles) +
                            " particle lines; expected at most 10^7 particles");
        }
    }
    if (data_lines == 0)
        throw model::Error(path + ": no box line \"Lx Ly Lz\"; the file holds only comments and blank lines");

    // Pass 2: the values.  Particle lines are usually consecutive, so their line numbers (for
    // messages) are kept as the few points where the run of consecutive lines breaks.
    const std::size_t n = data_lines - 1;
    Configuration config;
    config.position.resize(3, static_cast<Eigen::Index>(n));
    config.radius.resize(static_cast<Eigen::Index>(n));
    std::vector<std::pair<std::size_t, std::size_t>> runs;  // (first particle, its line)
    bool have_box = false;
    std::size_t index = 0;
    std::array<std::string_view, 5> tokens;
    std::array<double, 3> box{};
    static constexpr std::array<const char*, 3> box_names{"Lx", "Ly", "Lz"};
    static constexpr std::array<const char*, 4> particle_names{"x", "y", "z", "radius"};

    LineReader reader(open());
    while (reader.next(line, path)) {
        const std::size_t line_number = reader.line_number();
        auto where = [&] { return at(path, line_number); };
        const LineKind kind = classify(line, path, line_number);
        if (kind == LineKind::blank) continue;
        if (kind == LineKind::comment) {
            std::string text = line.substr(line.find('#') + 1);
            if (!text.empty() && text.front() == ' ') text.erase(0, 1);
            config.comments.push_back(std::move(text));
            continue;
        }

        const std::size_t count = split(line, tokens);
        if (!have_box) {
            if (count != 3)
                throw model::Error(where() + ": expected 3 numbers \"Lx Ly Lz\" (the box line, first after "
                                    "the comments), got " + std::to_string(count));
            for (int d = 0; d < 3; ++d) {
                box[d] = parse_field(tokens[d], box_names[d], path, line_number);
                if (!(box[d] > 0))
                    throw model::Error(where() + ": " + box_names[d] + " = " + std::string(tokens[d]) +
                                " is out of range; expected " + box_names[d] + " > 0");
                if (box[d] > max_box_edge)
                    throw model::Error(where() + ": " + box_names[d] + " = " + std::string(tokens[d]) +
                                " is out of range; expected " + box_names[d] + " <= " + model::shortest_text(max_box_edge) +
                                " (positions would lose their resolution)");
            }
            have_box = true;
            continue;
        }

        if (index == n) throw model::Error(where() + ": the file changed while it was being read");
        if (count != 4)
            throw model::Error(where() + ": expected 4 numbers \"x y z radius\", got " + std::to_string(count));
        std::array<double, 4> v{};
        for (int k = 0; k < 4; ++k) v[k] = parse_field(tokens[k], particle_names[k], path, line_number);
        if (!(v[3] > 0))
            throw model::Error(where() + ": radius = " + std::string(tokens[3]) +
                        " is out of range; expected radius > 0");
        for (int d = 0; d < 3; ++d) {
            const double tol = box_tolerance * box[d];
            if (!(v[d] >= -tol && v[d] < box[d] + tol))
                throw model::Error(where() + ": particle " + std::to_string(index) + ": " +
                            particle_names[d] + " = " + std::string(tokens[d]) +
                            " is outside the box; expected 0 <= " + particle_names[d] + " < " +
                            box_names[d] + " = " + model::shortest_text(box[d]));
        }
        const auto c = static_cast<Eigen::Index>(index);
        config.position.col(c) << v[0], v[1], v[2];
        config.radius(c) = v[3];
        if (runs.empty() || runs.back().second + (index - runs.back().first) != line_number)
            runs.emplace_back(index, line_number);
        ++index;
    }
    if (index != n) throw model::Error(path + ": the file changed while it was being read");
    if (n < 2)
        throw model::Error(path + ": " + std::to_string(n) + (n == 1 ? " particle" : " particles") +
                    "; expected at least 2");
    config.lx = box[0];
    config.ly = box[1];
    config.lz = box[2];
    auto line_of = [&](std::size_t i) {
        const auto it = std::upper_bound(runs.begin(), runs.end(), i,
                                         [](std::size_t k, const auto& run) { return k < run.first; });
        return std::prev(it)->second + (i - std::prev(it)->first);
    };

    // Lengths are in units of the smaller radius, so the smallest radius must be 1.
    Eigen::Index i_min = 0, i_max = 0;
    const double a_min = config.radius.minCoeff(&i_min);
    const double a_max = config.radius.maxCoeff(&i_max);
    if (std::abs(a_min - 1.0) > radius_tolerance)
        throw model::Error(at(path, line_of(static_cast<std::size_t>(i_min))) +
                    ": the smallest radius is " + model::shortest_text(a_min) + " (particle " +
                    std::to_string(i_min) +
                    "); expected 1, since lengths are in units of the smaller radius a");

    // A particle must not overlap its own periodic image.
    for (int d = 0; d < 3; ++d)
        if (box[d] < 2.0 * a_max)
            throw model::Error(path + ": " + box_names[d] + " = " + model::shortest_text(box[d]) +
                        " is smaller than the largest diameter " + model::shortest_text(2.0 * a_max) +
                        " (particle " + std::to_string(i_max) + ", line " +
                        std::to_string(line_of(static_cast<std::size_t>(i_max))) +
                        "); expected " + box_names[d] + " >= 2 * max radius");

    // Overlaps, relative to the smaller radius of each pair; report the worst pair.
    double worst = -1;
    std::size_t worst_i = 0, worst_j = 0, too_deep = 0;
    double worst_overlap = 0;
    for_each_close_pair(config, 2.0 * a_max, [&](std::size_t i, std::size_t j, double r) {
        const double ai = config.radius(static_cast<Eigen::Index>(i));
        const double aj = config.radius(static_cast<Eigen::Index>(j));
        const double overlap = ai + aj - r;
        if (overlap <= 0) return;
        const double relative = overlap / std::min(ai, aj);
        if (relative > max_overlap) ++too_deep;
        if (relative > worst) {
            worst = relative;
            worst_i = i;
            worst_j = j;
            worst_overlap = overlap;
        }
    });
    if (too_deep > 0) {
        std::ostringstream msg;
        msg << path << ": particles " << worst_i << " (line " << line_of(worst_i) << ") and "
            << worst_j << " (line " << line_of(worst_j) << ") overlap by " << model::shortest_text(worst_overlap)
            << " a = " << model::shortest_text(worst) << " x the smaller radius; expected at most max_overlap = "
            << model::shortest_text(max_overlap) << " x the smaller radius (" << too_deep
            << (too_deep == 1 ? " pair exceeds it)" : " pairs exceed it)");
        throw model::Error(msg.str());
    }
    return config;
}

}  // namespace

Configuration read_configuration(const std::string& path, double max_overlap)
{
    return read_lines(
        [&]() -> std::unique_ptr<std::istream> {
            auto in = std::make_unique<std::ifstream>(path, std::ios::binary);
            if (!in->is_open())
                throw model::Error(path + ": cannot open for reading (" + std::strerror(errno) + ")");
            return in;
        },
        path, max_overlap);
}

Configuration parse_configuration_text(const std::string& text, const std::string& source,
                                       double max_overlap)
{
    return read_lines([&] { return std::make_unique<std::istringstream>(text); },
                      source.empty() ? "<configuration>" : source, max_overlap);
}

void write_configuration(const std::string& path, const Configuration& config)
{
    const std::size_t n = config.size();
    if (config.position.rows() != 3 || static_cast<std::size_t>(config.position.cols()) != n)
        throw model::Error(path + ": cannot write a configuration whose positions (" +
                    std::to_string(config.position.rows()) + " x " +
                    std::to_string(config.position.cols()) + ") do not match its " +
                    std::to_string(n) + " radii");
    for (const auto& c : config.comments)
        if (c.find_first_of("\r\n") != std::string::npos)
            throw model::Error(path + ": cannot write a comment containing a line break: " + quote_token(c));

    // Everything goes to a temporary name first, so a crash never leaves half a file.
    const std::string tmp = path + ".tmp";
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw model::Error(tmp + ": cannot open for writing (" + std::strerror(errno) + ")");

    std::string out;
    auto flush_buffer = [&](bool force) {
        if (out.size() < (1u << 20) && !force) return true;
        const bool ok = std::fwrite(out.data(), 1, out.size(), f) == out.size();
        out.clear();
        return ok;
    };
    auto put = [&](double v) {
        std::array<char, 40> buf{};
        const auto res =
            std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::general, 17);
        out.append(buf.data(), res.ptr);
    };

    bool ok = true;
    for (const auto& c : config.comments) out += "# " + c + "\n";
    put(config.lx);
    out += ' ';
    put(config.ly);
    out += ' ';
    put(config.lz);
    out += '\n';
    for (std::size_t i = 0; i < n && ok; ++i) {
        const auto c = static_cast<Eigen::Index>(i);
        for (int d = 0; d < 3; ++d) {
            put(config.position(d, c));
            out += ' ';
        }
        put(config.radius(c));
        out += '\n';
        ok = flush_buffer(false);
    }
    ok = ok && flush_buffer(true);
    ok = ok && std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
    const int saved = errno;
    ok = (std::fclose(f) == 0) && ok;
    if (!ok) {
        std::remove(tmp.c_str());
        throw model::Error(tmp + ": write failed (" + std::strerror(saved ? saved : errno) + ")");
    }

    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::remove(tmp.c_str());
        throw model::Error(path + ": cannot rename " + tmp + " into place (" + ec.message() + ")");
    }
}

}  // namespace io
