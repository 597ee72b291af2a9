// scene_schema_test.cpp: the schema table (engine/io/scene_schema.hpp) against the parser's allowed keys
// and ranges, the writer's keys and defaults, and scenes/shear.toml.
#include "engine/io/scene_parser.hpp"
#include "engine/io/scene_schema.hpp"
#include "engine/model/error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

const std::string base = "[run]\nflow = \"shear\"\nrate = 0.02\n[particles.generator]\nn = 200\n";

std::string section_of(std::string_view key) { return std::string(key.substr(0, key.rfind('.'))); }
std::string name_of(std::string_view key) { return std::string(key.substr(key.rfind('.') + 1)); }

// The parser's message for a scene, or "" when it parses.
std::string refusal(const std::string& text, const std::vector<std::string>& overrides = {})
{
    try {
        io::parse_scene_text(text, "s.toml", overrides);
    } catch (const model::Error& e) {
        return e.what();
    }
    return "";
}

std::set<std::string> schema_keys_of(const std::string& section)
{
    std::set<std::string> out;
    for (const auto& k : io::scene_schema())
        if (section_of(k.key) == section) out.insert(name_of(k.key));
    return out;
}

// The keys a section allows, as the parser lists them for an unknown key.
std::set<std::string> allowed_in(const std::string& section, const std::string& text)
{
    const std::string msg = refusal(text);
    const std::string tag = "(allowed in [" + section + "]: ";
    const auto at = msg.find(tag);
    EXPECT_NE(at, std::string::npos) << msg;
    if (at == std::string::npos) return {};
    std::string list = msg.substr(at + tag.size());
    list = list.substr(0, list.find(')'));
    std::set<std::string> out;
    std::stringstream ss(list);
    for (std::string item; std::getline(ss, item, ',');) {
        item.erase(0, item.find_first_not_of(' '));
        out.insert(item);
    }
    return out;
}

// section -> key -> value text of the `key = value` lines of a TOML text (comments and
// commented-out keys when `commented`).
std::map<std::string, std::map<std::string, std::string>> key_lines(const std::string& text, bool commented)
{
    std::map<std::string, std::map<std::string, std::string>> out;
    std::string section;
    std::stringstream ss(text);
    for (std::string line; std::getline(ss, line);) {
        std::string t = line;
        if (t.rfind("[[", 0) == 0 || t.rfind("# [[", 0) == 0) {
            section = t.substr(t.find("[[") + 2, t.find("]]") - t.find("[[") - 2);
            continue;
        }
        if (t.rfind('[', 0) == 0) {
            section = t.substr(1, t.find(']') - 1);
            continue;
        }
        const bool is_comment = t.rfind('#', 0) == 0;
        if (is_comment) {
            if (!commented) continue;
            t = t.substr(t.find_first_not_of("# "));
        }
        const auto eq = t.find(" = ");
        if (eq == std::string::npos || t.find_first_of(" \t") < eq) continue;
        std::string value = t.substr(eq + 3);
        const auto hash = value.find("  #");
        if (hash != std::string::npos) value = value.substr(0, hash);
        value.erase(value.find_last_not_of(' ') + 1);
        out[section][t.substr(0, eq)] = is_comment ? "#" + value : value;
    }
    return out;
}

bool same_value(const std::string& a, const std::string& b);

// Arrays element by element.
bool same_array(const std::string& a, const std::string& b)
{
    auto items = [](std::string t) {
        std::vector<std::string> out;
        t = t.substr(1, t.size() - 2);
        std::stringstream ss(t);
        for (std::string item; std::getline(ss, item, ',');) {
            item.erase(0, item.find_first_not_of(' '));
            item.erase(item.find_last_not_of(' ') + 1);
            out.push_back(item);
        }
        return out;
    };
    const auto x = items(a), y = items(b);
    return x.size() == y.size() && std::equal(x.begin(), x.end(), y.begin(), same_value);
}

// Two TOML value texts mean the same value (numbers compared as numbers).
bool same_value(const std::string& a, const std::string& b)
{
    if (a == b) return true;
    if (a.size() > 1 && b.size() > 1 && a.front() == '[' && b.front() == '[') return same_array(a, b);
    try {
        std::size_t ia = 0, ib = 0;
        const double x = std::stod(a, &ia), y = std::stod(b, &ib);
        return ia == a.size() && ib == b.size() && x == y;
    } catch (...) {
        return false;
    }
}

}  // namespace

TEST(SceneSchema, EverySectionAllowsExactlyTheSchemaKeys)
{
    const std::map<std::string, std::string> probe = {
        {"run", "[run]\nzz_unknown = 1\nflow = \"shear\"\nrate = 0.02\n[particles.generator]\nn = 200\n"},
        {"particles", base + "[particles]\nzz_unknown = 1\n"},
        {"particles.generator", base + "zz_unknown = 1\n"},
        {"physics", base + "[physics]\nzz_unknown = 1\n"},
        {"numerics", base + "[numerics]\nzz_unknown = 1\n"},
        {"output", base + "[output]\nzz_unknown = 1\n"},
        {"run.stage", "[run]\nflow = \"shear\"\n[[run.stage]]\nrate = 0.02\nstrain = 0.1\nzz_unknown = 1\n"
                      "[particles.generator]\nn = 200\n"},
    };
    const std::map<std::string, std::string> subtables = {{"run", "stage"}, {"particles", "generator"}};
    for (const auto& [section, text0] : probe) {
        SCOPED_TRACE(section);
        const std::string& text = text0;
        std::set<std::string> want = schema_keys_of(section);
        if (subtables.count(section)) want.insert(subtables.at(section));
        EXPECT_EQ(allowed_in(section == "run.stage" ? "run.stage[1]" : section, text), want);
    }
}

TEST(SceneSchema, EveryRangeIsTheOneTheParserStates)
{
    int checked = 0;
    for (const auto& k : io::scene_schema()) {
        if (k.expected.empty() || section_of(k.key) == "run.stage") continue;
        SCOPED_TRACE(std::string(k.key));
        std::string text = base;
        std::vector<std::string> overrides;
        const std::string key(k.key);
        if (key == "run.beta3") text = "[run]\nflow = \"mixed\"\nrate = 0.02\n[particles.generator]\nn = 200\n";
        if (key == "run.stress") text = "[run]\nflow = \"shear\"\ncontrol = \"stress\"\n[particles.generator]\nn = 200\n";
        if (key == "run.rate" || key == "run.flow") text = "[run]\nflow = \"shear\"\n[particles.generator]\nn = 200\n";
        std::string bad = "-1e300";
        if (k.type == "string" || k.type == "boolean" || k.type.find("auto") != std::string_view::npos ||
            k.type.find("\"kt\"") != std::string_view::npos)
            bad = "\"zz_bad\"";
        if (k.type == "array") bad = "[-1e300, 1, 1]";
        overrides.push_back(key + "=" + bad);
        const std::string msg = refusal(text, overrides);
        const std::string tail = "expected " + std::string(k.expected);
        EXPECT_TRUE(msg.size() >= tail.size() && msg.compare(msg.size() - tail.size(), tail.size(), tail) == 0)
            << "parser: " << msg << "\nschema: " << tail;
        ++checked;
    }
    EXPECT_GT(checked, 40);
}

TEST(SceneSchema, TheWriterWritesEveryKeyAtTheSchemaDefault)
{
    const auto written = key_lines(io::scene_to_toml(io::parse_scene_text(base, "s.toml")), false);
    std::set<std::string> schema;
    for (const auto& k : io::scene_schema()) schema.insert(std::string(k.key));
    for (const auto& [section, keys] : written)
        for (const auto& [name, value] : keys) EXPECT_TRUE(schema.count(section + "." + name)) << section << "." << name;
    // The base sets n; mu is an input alias the writer resolves into mu_static and mu_dynamic.
    const std::set<std::string> not_written_as_default = {"particles.generator.n", "physics.mu"};
    for (const auto& k : io::scene_schema()) {
        if (k.default_value.empty() || not_written_as_default.count(std::string(k.key))) continue;
        SCOPED_TRACE(std::string(k.key));
        const auto s = written.find(section_of(k.key));
        ASSERT_NE(s, written.end());
        const auto v = s->second.find(name_of(k.key));
        ASSERT_NE(v, s->second.end()) << "not written";
        EXPECT_TRUE(same_value(v->second, std::string(k.default_value))) << v->second << " against " << k.default_value;
    }
}

TEST(SceneSchema, ShearTomlShowsEveryKeyAtItsDefault)
{
    std::ifstream in(std::string(SUSPFLOW_SOURCE_DIR) + "/scenes/shear.toml");
    ASSERT_TRUE(in);
    std::stringstream ss;
    ss << in.rdbuf();
    const auto lines = key_lines(ss.str(), true);
    for (const auto& k : io::scene_schema()) {
        SCOPED_TRACE(std::string(k.key));
        const auto s = lines.find(section_of(k.key));
        ASSERT_NE(s, lines.end());
        const auto v = s->second.find(name_of(k.key));
        ASSERT_NE(v, s->second.end()) << "missing from scenes/shear.toml";
        if (!k.default_value.empty() && v->second.rfind('#', 0) != 0)
            EXPECT_TRUE(same_value(v->second, std::string(k.default_value))) << v->second << " against " << k.default_value;
    }
}

TEST(SceneSchema, TheHelpTextListsEveryKey)
{
    const std::string text = io::scene_schema_text();
    for (const auto& k : io::scene_schema()) EXPECT_NE(text.find("  " + name_of(k.key) + " ("), std::string::npos) << k.key;
    EXPECT_NE(text.find("[[run.stage]]"), std::string::npos);
}
