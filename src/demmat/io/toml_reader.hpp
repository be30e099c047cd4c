#pragma once
// Typed, checked access to one TOML table of a scenario file.
//
// Every read names its key, what it expects and (for numbers) the allowed range and unit, so an
// error can say "keel.toml:14: materials.grain.nu: expected a number in (-1, 0.5), got 0.7".
// Each reader remembers the keys it was asked for; finish() then rejects any other key with a
// did-you-mean, which catches typos that would otherwise silently fall back to a default.
// Every value read, given or defaulted, is copied into a "resolved" table, which run.json
// records so a run documents every setting it used.
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/io/scenario_error.hpp"

namespace demmat::io {

struct Range {
    double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
    bool lo_open = false, hi_open = false;
    static Range any() { return {}; }
    static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
    static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
    static Range open(double lo, double hi) { return {lo, hi, true, true}; }
    static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
    bool contains(double v) const;
    std::string describe() const;
};

class TomlReader {
public:
    TomlReader(const toml::table& table, std::string path, std::shared_ptr<const std::string> file,
               toml::table* resolved);

    const std::string& path() const { return path_; }
    const std::string& file() const { return *file_; }
    bool has(std::string_view key) const { return table_->contains(key); }
    bool has_table(std::string_view key) const { return table_->get_as<toml::table>(key) != nullptr; }

    double number(std::string_view key, std::optional<double> fallback, Range range = Range::any(),
                  std::string_view unit = "");
    std::optional<double> optional_number(std::string_view key, Range range = Range::any(), std::string_view unit = "");
    std::int64_t integer(std::string_view key, std::optional<std::int64_t> fallback, std::int64_t lo, std::int64_t hi);
    bool boolean(std::string_view key, std::optional<bool> fallback);
    std::string string(std::string_view key, std::optional<std::string> fallback,
                       const std::vector<std::string>& allowed = {});
    Vec3 vec3(std::string_view key, std::optional<Vec3> fallback);
    std::vector<Vec3> vec3_list(std::string_view key);
    std::vector<double> number_list(std::string_view key, Range range = Range::any());
    std::vector<std::string> string_list(std::string_view key, std::optional<std::vector<std::string>> fallback);

    TomlReader table(std::string_view key);                    // required sub-table
    std::optional<TomlReader> optional_table(std::string_view key);
    std::vector<TomlReader> table_array(std::string_view key);  // [[key]] entries; empty when absent
    // The keys of this table (for tables whose keys are names, like [materials.NAME]).
    std::vector<std::string> keys() const;

    // Rejects keys that no read asked for.
    void finish() const;

    [[noreturn]] void fail(std::string_view key, const std::string& message) const;
    int line_of(std::string_view key) const;
    std::string key_path(std::string_view key) const;

private:
    const toml::node* get(std::string_view key);
    void record(std::string_view key, toml::node&& value);

    const toml::table* table_;
    std::string path_;
    std::shared_ptr<const std::string> file_;
    toml::table* resolved_;
    std::set<std::string, std::less<>> asked_;
};

// Applies a command-line override "a.b.c=VALUE" to a parsed scenario. VALUE is read as a TOML
// value (number, boolean, array, quoted string), or as a bare string if it is none of those.
// A path element that names an array of tables picks the entry whose `name` matches (or a
// numeric index). Throws ScenarioError naming the override.
void apply_override(toml::table& root, const std::string& assignment);

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace demmat::io
