#include "demmat/io/toml_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fmt/format.h>
#include <sstream>

#include "demmat/io/input_file.hpp"

namespace demmat::io {

ScenarioError::ScenarioError(const std::string& file, int line, const std::string& key, const std::string& message)
    : std::runtime_error(fmt::format("{}{}{}{}", file, line > 0 ? fmt::format(":{}", line) : std::string(),
                                     key.empty() ? std::string(": ") : fmt::format(": {}: ", clipped(key, 200)),
                                     message)),
      file_(file),
      key_(key),
      message_(message),
      line_(line) {}

bool Range::contains(double v) const {
    if (!std::isfinite(v)) return false;
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
}

std::string Range::describe() const {
    const bool lo_inf = std::isinf(lo), hi_inf = std::isinf(hi);
    if (lo_inf && hi_inf) return "a finite number";
    if (hi_inf) return fmt::format("a number {} {}", lo_open ? ">" : ">=", lo);
    if (lo_inf) return fmt::format("a number {} {}", hi_open ? "<" : "<=", hi);
    return fmt::format("a number in {}{}, {}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
}

namespace {

std::string describe_node(const toml::node& n) {
    std::ostringstream s;
    if (n.is_string()) s << '"' << clipped(*n.value<std::string>()) << '"';
    else if (n.is_table()) s << "a table";
    else if (n.is_array()) s << "an array";
    else n.visit([&](auto&& v) { s << v; });
    return s.str();
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

}  // namespace

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
    std::string best;
    std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
    for (const auto& c : candidates) {
        const std::size_t d = edit_distance(word, c);
        if (d < best_d) {
            best_d = d;
            best = c;
        }
    }
    return best;
}

TomlReader::TomlReader(const toml::table& table, std::string path, std::shared_ptr<const std::string> file,
                       toml::table* resolved)
    : table_(&table), path_(std::move(path)), file_(std::move(file)), resolved_(resolved) {}

std::string TomlReader::key_path(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

int TomlReader::line_of(std::string_view key) const {
    if (const auto* n = table_->get(key)) return static_cast<int>(n->source().begin.line);
    return static_cast<int>(table_->source().begin.line);
}

void TomlReader::fail(std::string_view key, const std::string& message) const {
    throw ScenarioError(*file_, line_of(key), key_path(key), message);
}

const toml::node* TomlReader::get(std::string_view key) {
    asked_.insert(std::string(key));
    return table_->get(key);
}

void TomlReader::record(std::string_view key, toml::node&& value) {
    if (!resolved_) return;
    value.visit([&](auto&& v) { resolved_->insert_or_assign(key, std::move(v)); });
}

double TomlReader::number(std::string_view key, std::optional<double> fallback, Range range, std::string_view unit) {
    const auto* n = get(key);
    const std::string unit_text = unit.empty() ? "" : fmt::format(" ({})", unit);
    if (!n) {
        if (!fallback) fail(key, fmt::format("is required: expected {}{}", range.describe(), unit_text));
        if (resolved_) resolved_->insert_or_assign(key, *fallback);
        return *fallback;
    }
    if (!n->is_integer() && !n->is_floating_point())
        fail(key, fmt::format("expected {}{}, got {}", range.describe(), unit_text, describe_node(*n)));
    const double v = n->is_integer() ? static_cast<double>(*n->value<std::int64_t>()) : *n->value<double>();
    if (!range.contains(v)) fail(key, fmt::format("expected {}{}, got {}", range.describe(), unit_text, v));
    if (resolved_) resolved_->insert_or_assign(key, v);
    return v;
}

std::optional<double> TomlReader::optional_number(std::string_view key, Range range, std::string_view unit) {
    if (!has(key)) {
        asked_.insert(std::string(key));
        return std::nullopt;
    }
    return number(key, std::nullopt, range, unit);
}

std::int64_t TomlReader::integer(std::string_view key, std::optional<std::int64_t> fallback, std::int64_t lo,
                                 std::int64_t hi) {
    const auto* n = get(key);
    if (!n) {
        if (!fallback) fail(key, fmt::format("is required: expected an integer in [{}, {}]", lo, hi));
        if (resolved_) resolved_->insert_or_assign(key, *fallback);
        return *fallback;
    }
    std::int64_t v = 0;
    if (n->is_integer()) v = *n->value<std::int64_t>();
    else if (n->is_floating_point() && std::floor(*n->value<double>()) == *n->value<double>() &&
             std::abs(*n->value<double>()) < 9e15)
        v = static_cast<std::int64_t>(*n->value<double>());
    else fail(key, fmt::format("expected an integer in [{}, {}], got {}", lo, hi, describe_node(*n)));
    if (v < lo || v > hi) fail(key, fmt::format("expected an integer in [{}, {}], got {}", lo, hi, v));
    if (resolved_) resolved_->insert_or_assign(key, v);
    return v;
}

bool TomlReader::boolean(std::string_view key, std::optional<bool> fallback) {
    const auto* n = get(key);
    if (!n) {
        if (!fallback) fail(key, "is required: expected true or false");
        if (resolved_) resolved_->insert_or_assign(key, *fallback);
        return *fallback;
    }
    if (!n->is_boolean()) fail(key, fmt::format("expected true or false, got {}", describe_node(*n)));
    if (resolved_) resolved_->insert_or_assign(key, *n->value<bool>());
    return *n->value<bool>();
}

std::string TomlReader::string(std::string_view key, std::optional<std::string> fallback,
                               const std::vector<std::string>& allowed) {
    const auto* n = get(key);
    std::string choices;
    for (const auto& a : allowed) choices += (choices.empty() ? "" : ", ") + ("'" + a + "'");
    const std::string expected = allowed.empty() ? "a string" : "one of " + choices;
    if (!n) {
        if (!fallback) fail(key, "is required: expected " + expected);
        if (resolved_) resolved_->insert_or_assign(key, *fallback);
        return *fallback;
    }
    if (!n->is_string()) fail(key, fmt::format("expected {}, got {}", expected, describe_node(*n)));
    std::string v = *n->value<std::string>();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
        const auto guess = closest_match(v, allowed);
        fail(key, fmt::format("expected {}, got '{}'{}", expected, clipped(v),
                              guess.empty() ? "" : fmt::format(" (did you mean '{}'?)", guess)));
    }
    if (resolved_) resolved_->insert_or_assign(key, v);
    return v;
}

namespace {

bool to_vec3(const toml::node& n, Vec3& out) {
    const auto* a = n.as_array();
    if (!a || a->size() != 3) return false;
    double c[3];
    for (std::size_t k = 0; k < 3; ++k) {
        const auto& e = *a->get(k);
        if (e.is_integer()) c[k] = static_cast<double>(*e.value<std::int64_t>());
        else if (e.is_floating_point()) c[k] = *e.value<double>();
        else return false;
        if (!std::isfinite(c[k])) return false;
    }
    out = {c[0], c[1], c[2]};
    return true;
}

toml::array to_array(const Vec3& v) { return toml::array{v.x, v.y, v.z}; }

}  // namespace

Vec3 TomlReader::vec3(std::string_view key, std::optional<Vec3> fallback) {
    const auto* n = get(key);
    if (!n) {
        if (!fallback) fail(key, "is required: expected an array of 3 finite numbers [x, y, z]");
        if (resolved_) resolved_->insert_or_assign(key, to_array(*fallback));
        return *fallback;
    }
    Vec3 v;
    if (!to_vec3(*n, v)) fail(key, fmt::format("expected an array of 3 finite numbers [x, y, z], got {}", describe_node(*n)));
    if (resolved_) resolved_->insert_or_assign(key, to_array(v));
    return v;
}

std::vector<Vec3> TomlReader::vec3_list(std::string_view key) {
    const auto* n = get(key);
    if (!n) fail(key, "is required: expected an array of [x, y, z] arrays");
    const auto* a = n->as_array();
    if (!a) fail(key, fmt::format("expected an array of [x, y, z] arrays, got {}", describe_node(*n)));
    std::vector<Vec3> out;
    toml::array rec;
    for (std::size_t k = 0; k < a->size(); ++k) {
        Vec3 v;
        if (!to_vec3(*a->get(k), v))
            fail(key, fmt::format("entry {} : expected [x, y, z] with 3 finite numbers, got {}", k, describe_node(*a->get(k))));
        out.push_back(v);
        rec.push_back(to_array(v));
    }
    if (resolved_) resolved_->insert_or_assign(key, std::move(rec));
    return out;
}

std::vector<double> TomlReader::number_list(std::string_view key, Range range) {
    const auto* n = get(key);
    if (!n) fail(key, "is required: expected an array of numbers");
    const auto* a = n->as_array();
    if (!a) fail(key, fmt::format("expected an array of numbers, got {}", describe_node(*n)));
    std::vector<double> out;
    toml::array rec;
    for (std::size_t k = 0; k < a->size(); ++k) {
        const auto& e = *a->get(k);
        if (!e.is_integer() && !e.is_floating_point())
            fail(key, fmt::format("entry {}: expected {}, got {}", k, range.describe(), describe_node(e)));
        const double v = e.is_integer() ? static_cast<double>(*e.value<std::int64_t>()) : *e.value<double>();
        if (!range.contains(v)) fail(key, fmt::format("entry {}: expected {}, got {}", k, range.describe(), v));
        out.push_back(v);
        rec.push_back(v);
    }
    if (resolved_) resolved_->insert_or_assign(key, std::move(rec));
    return out;
}

std::vector<std::string> TomlReader::string_list(std::string_view key, std::optional<std::vector<std::string>> fallback) {
    const auto* n = get(key);
    if (!n) {
        if (!fallback) fail(key, "is required: expected an array of strings");
        toml::array rec;
        for (const auto& s : *fallback) rec.push_back(s);
        if (resolved_) resolved_->insert_or_assign(key, std::move(rec));
        return *fallback;
    }
    const auto* a = n->as_array();
    if (!a) fail(key, fmt::format("expected an array of strings, got {}", describe_node(*n)));
    std::vector<std::string> out;
    toml::array rec;
    for (std::size_t k = 0; k < a->size(); ++k) {
        if (!a->get(k)->is_string()) fail(key, fmt::format("entry {}: expected a string", k));
        out.push_back(*a->get(k)->value<std::string>());
        rec.push_back(out.back());
    }
    if (resolved_) resolved_->insert_or_assign(key, std::move(rec));
    return out;
}

TomlReader TomlReader::table(std::string_view key) {
    auto t = optional_table(key);
    if (t) return std::move(*t);
    // missing because misspelt ([simulaton]): name the table given, at its line, rather than
    // only "is required" (finish() would name it as unknown, but is not reached)
    std::string typo;
    for (const auto& [k, v] : *table_) {
        const std::string given(k.str());
        if (v.is_table() && !asked_.count(given) && closest_match(given, {std::string(key)}) == key &&
            (typo.empty() || given < typo))
            typo = given;
    }
    if (!typo.empty())
        throw ScenarioError(*file_, static_cast<int>(table_->get(typo)->source().begin.line), key_path(key),
                            fmt::format("is required: expected a table (the file has '{}': did you mean '{}'?)",
                                        clipped(typo), key));
    fail(key, "is required: expected a table");
}

std::optional<TomlReader> TomlReader::optional_table(std::string_view key) {
    const auto* n = get(key);
    if (!n) return std::nullopt;
    const auto* t = n->as_table();
    if (!t) fail(key, fmt::format("expected a table, got {}", describe_node(*n)));
    toml::table* sub = nullptr;
    if (resolved_) {
        resolved_->insert_or_assign(key, toml::table{});
        sub = resolved_->get(key)->as_table();
    }
    return TomlReader(*t, key_path(key), file_, sub);
}

std::vector<TomlReader> TomlReader::table_array(std::string_view key) {
    const auto* n = get(key);
    std::vector<TomlReader> out;
    if (!n) return out;
    const auto* a = n->as_array();
    if (!a || !a->is_array_of_tables())
        fail(key, fmt::format("expected an array of tables ([[{}]] entries), got {}", key, describe_node(*n)));
    toml::array* rec = nullptr;
    if (resolved_) {
        toml::array entries;
        for (std::size_t k = 0; k < a->size(); ++k) entries.push_back(toml::table{});
        resolved_->insert_or_assign(key, std::move(entries));
        rec = resolved_->get(key)->as_array();
    }
    for (std::size_t k = 0; k < a->size(); ++k)
        out.emplace_back(*a->get(k)->as_table(), fmt::format("{}[{}]", key_path(key), k), file_,
                         rec ? rec->get(k)->as_table() : nullptr);
    return out;
}

std::vector<std::string> TomlReader::keys() const {
    std::vector<std::string> out;
    for (const auto& [k, v] : *table_) out.emplace_back(k.str());
    return out;
}

void TomlReader::finish() const {
    const std::vector<std::string> known(asked_.begin(), asked_.end());
    for (const auto& [k, v] : *table_) {
        const std::string key(k.str());
        if (asked_.count(key)) continue;
        const auto guess = closest_match(key, known);
        throw ScenarioError(*file_, static_cast<int>(v.source().begin.line), key_path(key),
                            fmt::format("unknown key{}", guess.empty() ? "" : fmt::format(" (did you mean '{}'?)", guess)));
    }
}

void apply_override(toml::table& root, const std::string& assignment) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
        throw ScenarioError("--set", 0, assignment, "expected KEY=VALUE, for example materials.grain.E=1e8");
    const std::string path = assignment.substr(0, eq), text = assignment.substr(eq + 1);
    std::vector<std::string> parts;
    for (std::size_t start = 0;;) {
        const auto dot = path.find('.', start);
        parts.push_back(path.substr(start, dot - start));
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    for (const auto& p : parts)
        if (p.empty()) throw ScenarioError("--set", 0, path, "empty key in the path");

    // the value, as TOML if it parses as one
    toml::table parsed;
    try {
        parsed = toml::parse("v = " + text);
    } catch (const toml::parse_error&) {
        parsed.insert_or_assign("v", text);
    }
    toml::table* t = &root;
    for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
        toml::node* n = t->get(parts[k]);
        if (!n) {
            t->insert_or_assign(parts[k], toml::table{});
            n = t->get(parts[k]);
        }
        if (auto* arr = n->as_array(); arr && arr->is_array_of_tables()) {
            const std::string& sel = parts[k + 1];
            toml::table* found = nullptr;
            for (auto& e : *arr)
                if (auto* et = e.as_table(); et && et->get("name") && et->get("name")->value<std::string>() == sel)
                    found = et;
            std::size_t index = 0;
            const auto [ptr, ec] = std::from_chars(sel.data(), sel.data() + sel.size(), index);
            if (!found && ec == std::errc{} && ptr == sel.data() + sel.size() && index < arr->size())
                found = arr->get(index)->as_table();
            if (!found)
                throw ScenarioError("--set", 0, path,
                                    fmt::format("'{}' has no entry named (or numbered) '{}'", clipped(parts[k]), clipped(sel)));
            t = found;
            ++k;
            if (k + 1 >= parts.size())
                throw ScenarioError("--set", 0, path, "the path ends at an array entry: name a key inside it");
            continue;
        }
        t = n->as_table();
        if (!t) throw ScenarioError("--set", 0, path, fmt::format("'{}' is not a table", clipped(parts[k])));
    }
    parsed.get("v")->visit([&](auto&& v) { t->insert_or_assign(parts.back(), v); });
}

}  // namespace demmat::io
