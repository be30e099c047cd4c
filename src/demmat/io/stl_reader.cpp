// STL reader: ASCII and binary STL triangle meshes to polygon walls. Formats, the detection rule
// and the error and degeneracy policies are described in stl_reader.hpp.
#include "demmat/io/stl_reader.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>
#include <memory>
#include <optional>
#include <system_error>

#include "demmat/io/input_file.hpp"

namespace demmat::io {

namespace {

constexpr std::size_t kBinaryHeader = 80;         // free text
constexpr std::size_t kBinaryPrefix = 84;         // header + uint32 triangle count
constexpr std::size_t kBinaryRecord = 50;         // normal, 3 vertices (12 float32), uint16
constexpr double kDegenerateArea = 1e-10;         // kept: |(b-a) x (c-a)| > this * L^2
constexpr double kMaxAsciiCoordinate = 1e100;     // beyond, the area test could overflow
constexpr std::size_t kQuoteLimit = 80;           // characters of input quoted in a message

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

std::string_view trim(std::string_view s) {
    std::size_t b = 0, e = s.size();
    while (b < e && is_space(s[b])) ++b;
    while (e > b && is_space(s[e - 1])) --e;
    return s.substr(b, e - b);
}

bool iequals(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k) {
        const auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; };
        if (lower(a[k]) != lower(b[k])) return false;
    }
    return true;
}

// Input quoted in a message: printable ASCII as is, other bytes as \xNN, long text cut short.
std::string quote(std::string_view s) {
    std::string out = "'";
    for (std::size_t k = 0; k < s.size() && k < kQuoteLimit; ++k) {
        const auto c = static_cast<unsigned char>(s[k]);
        if (c >= 0x20 && c < 0x7f)
            out += static_cast<char>(c);
        else
            out += fmt::format("\\x{:02x}", static_cast<unsigned>(c));
    }
    if (s.size() > kQuoteLimit) out += "...";
    out += "'";
    return out;
}

// Control bytes that no text file holds (tab, newlines, vertical tab and form feed aside).
bool looks_binary(std::string_view bytes) {
    return std::any_of(bytes.begin(), bytes.end(), [](char ch) {
        const auto c = static_cast<unsigned char>(ch);
        return (c < 0x20 && !is_space(ch)) || c == 0x7f;
    });
}

std::string_view skip_bom_and_space(std::string_view bytes) {
    if (bytes.substr(0, 3) == "\xEF\xBB\xBF") bytes.remove_prefix(3);
    std::size_t k = 0;
    while (k < bytes.size() && is_space(bytes[k])) ++k;
    return bytes.substr(k);
}

// First word, after an optional byte order mark and whitespace, is "solid".
bool starts_with_solid(std::string_view bytes) {
    const std::string_view s = skip_bom_and_space(bytes);
    if (s.size() < 5 || !iequals(s.substr(0, 5), "solid")) return false;
    return s.size() == 5 || is_space(s[5]);
}

// A kept triangle has an area well clear of zero against its longest edge and is accepted by
// validate() as a polygon wall as it stands.
bool is_degenerate(const std::array<Vec3, 3>& t) {
    const Vec3 e0 = t[1] - t[0], e1 = t[2] - t[1], e2 = t[0] - t[2];
    const double longest2 = std::max({norm2(e0), norm2(e1), norm2(e2)});
    if (!(norm(cross(e0, t[2] - t[0])) > kDegenerateArea * longest2)) return true;
    return !validate(WallDef::polygon({t[0], t[1], t[2]})).empty();
}

void add_triangle(StlMesh& mesh, const std::array<Vec3, 3>& t) {
    if (is_degenerate(t))
        ++mesh.dropped_degenerate;
    else
        mesh.triangles.push_back(t);
}

// ---------------------------------------------------------------------------------------------
// ASCII

struct Statement {
    std::size_t line = 0;
    std::string_view text;                  // the line, trimmed
    std::array<std::string_view, 6> tok{};  // its first words
    std::size_t words = 0;                  // how many words it has (may exceed tok.size())

    bool is(std::size_t k, std::string_view keyword) const { return k < words && k < tok.size() && iequals(tok[k], keyword); }
};

class AsciiParser {
public:
    AsciiParser(std::string_view data, const std::string& name) : data_(data), name_(name) {}

    StlMesh parse() {
        StlMesh mesh;
        Statement s;
        bool first = true;
        while (next(s)) {
            if (!s.is(0, "solid")) expected(first ? "'solid name'" : "'solid name' or end of file", s);
            if (first) mesh.solid_name = std::string(rest_after_first_word(s));
            first = false;
            while (true) {
                if (!next(s)) expected_at_end("'facet normal ni nj nk' or 'endsolid name'");
                if (s.is(0, "endsolid")) break;
                parse_facet(s, mesh);
            }
        }
        if (first) expected_at_end("'solid name'");
        return mesh;
    }

private:
    // The next non-blank line, split into words; false at the end of the input.
    bool next(Statement& s) {
        while (pos_ < data_.size()) {
            std::size_t end = data_.find('\n', pos_);
            if (end == std::string_view::npos) end = data_.size();
            const std::string_view raw = data_.substr(pos_, end - pos_);
            pos_ = end < data_.size() ? end + 1 : data_.size();
            ++line_;
            const std::string_view text = trim(raw);
            if (text.empty()) continue;
            s = Statement{};
            s.line = line_;
            s.text = text;
            std::size_t k = 0;
            while (k < text.size()) {
                while (k < text.size() && is_space(text[k])) ++k;
                if (k >= text.size()) break;
                const std::size_t b = k;
                while (k < text.size() && !is_space(text[k])) ++k;
                if (s.words < s.tok.size()) s.tok[s.words] = text.substr(b, k - b);
                ++s.words;
            }
            last_line_ = line_;
            return true;
        }
        return false;
    }

    static std::string_view rest_after_first_word(const Statement& s) {
        const auto skip = static_cast<std::size_t>(s.tok[0].data() - s.text.data()) + s.tok[0].size();
        return trim(s.text.substr(skip));
    }

    [[noreturn]] void expected(std::string_view what, const Statement& s) const {
        throw StlError(fmt::format("{}:{}: expected {}, got {}", name_, s.line, what, quote(s.text)));
    }

    [[noreturn]] void expected_at_end(std::string_view what) const {
        throw StlError(fmt::format("{}:{}: expected {} after this line, got end of file", name_, last_line_, what));
    }

    [[noreturn]] void fail(const Statement& s, const std::string& what) const {
        throw StlError(fmt::format("{}:{}: {} in {}", name_, s.line, what, quote(s.text)));
    }

    double number(const Statement& s, std::size_t k) const {
        std::string_view w = s.tok[k];
        if (!w.empty() && w.front() == '+') {  // from_chars refuses a '+' sign
            w.remove_prefix(1);
            if (!w.empty() && (w.front() == '-' || w.front() == '+')) w = {};  // "+-1": refused below
        }
        double v = 0;
        const auto [ptr, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
        const bool whole = !w.empty() && ptr == w.data() + w.size();
        if (ec == std::errc::result_out_of_range && whole)
            fail(s, fmt::format("number {} out of range", quote(s.tok[k])));
        if (ec != std::errc{} || !whole) fail(s, fmt::format("expected a number, got {}", quote(s.tok[k])));
        return v;
    }

    Statement expect(std::string_view keyword, std::string_view what) {
        Statement s;
        if (!next(s)) expected_at_end(what);
        if (!(s.words == 1 && s.is(0, keyword))) expected(what, s);
        return s;
    }

    void parse_facet(const Statement& facet, StlMesh& mesh) {
        constexpr std::string_view facet_form = "'facet normal ni nj nk' or 'endsolid name'";
        if (!(facet.words == 5 && facet.is(0, "facet") && facet.is(1, "normal"))) expected(facet_form, facet);
        for (std::size_t k = 2; k < 5; ++k) (void)number(facet, k);  // checked, then ignored

        Statement s;
        if (!next(s)) expected_at_end("'outer loop'");
        if (!(s.words == 2 && s.is(0, "outer") && s.is(1, "loop"))) expected("'outer loop'", s);

        std::array<Vec3, 3> tri;
        for (auto& p : tri) {
            if (!next(s)) expected_at_end("'vertex x y z'");
            if (!(s.words == 4 && s.is(0, "vertex"))) expected("'vertex x y z'", s);
            double c[3];
            for (std::size_t k = 0; k < 3; ++k) {
                c[k] = number(s, k + 1);
                if (!std::isfinite(c[k])) fail(s, fmt::format("non-finite coordinate {}", quote(s.tok[k + 1])));
                if (std::abs(c[k]) > kMaxAsciiCoordinate)
                    fail(s, fmt::format("coordinate {} out of range (magnitude above {:g})", quote(s.tok[k + 1]),
                                        kMaxAsciiCoordinate));
            }
            p = {c[0], c[1], c[2]};
        }
        expect("endloop", "'endloop'");
        expect("endfacet", "'endfacet'");
        add_triangle(mesh, tri);
    }

    std::string_view data_;
    const std::string& name_;
    std::size_t pos_ = 0;
    std::size_t line_ = 0;
    std::size_t last_line_ = 1;
};

// ---------------------------------------------------------------------------------------------
// Binary

std::uint32_t le32(std::string_view b, std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 4; ++k) v |= std::uint32_t{static_cast<unsigned char>(b[at + k])} << (8 * k);
    return v;
}

float lefloat(std::string_view b, std::size_t at) { return std::bit_cast<float>(le32(b, at)); }

// The size a binary file should have by its header's count (the header must be there).
std::uint64_t binary_size(std::string_view bytes) {
    return kBinaryPrefix + std::uint64_t{kBinaryRecord} * le32(bytes, kBinaryHeader);
}

std::string binary_name(std::string_view bytes) {
    std::string_view h = bytes.substr(0, kBinaryHeader);
    h = h.substr(0, h.find('\0'));
    h = trim(h);
    if (h.size() >= 5 && iequals(h.substr(0, 5), "solid") && (h.size() == 5 || is_space(h[5])))
        h = trim(h.substr(5));
    return std::string(h);
}

// Only called when bytes.size() == binary_size(bytes), which bounds every read below.
StlMesh parse_binary(std::string_view bytes, const std::string& name) {
    StlMesh mesh;
    mesh.binary = true;
    mesh.solid_name = binary_name(bytes);
    const std::uint32_t count = le32(bytes, kBinaryHeader);
    mesh.triangles.reserve(count);
    for (std::uint32_t t = 0; t < count; ++t) {
        const std::size_t at = kBinaryPrefix + std::size_t{kBinaryRecord} * t + 12;  // past the normal
        std::array<Vec3, 3> tri;
        for (std::size_t v = 0; v < 3; ++v) {
            const std::size_t p = at + 12 * v;
            const float x = lefloat(bytes, p), y = lefloat(bytes, p + 4), z = lefloat(bytes, p + 8);
            if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
                throw StlError(fmt::format("{}: binary STL triangle {} (0-based) has a non-finite coordinate "
                                           "in vertex {}: ({}, {}, {})",
                                           name, t, v, x, y, z));
            tri[v] = {double{x}, double{y}, double{z}};
        }
        add_triangle(mesh, tri);
    }
    return mesh;
}

[[noreturn]] void throw_binary_size(std::string_view bytes, const std::string& name, bool solid_with_binary) {
    const std::uint32_t count = le32(bytes, kBinaryHeader);
    const std::uint64_t expected = binary_size(bytes);
    const std::string why = solid_with_binary ? " (it begins with 'solid' but holds binary data, so it is not ASCII STL)"
                                              : " (it does not begin with 'solid', so it is not ASCII STL)";
    if (bytes.size() < expected)
        throw StlError(fmt::format("{}: truncated binary STL: the header declares {} triangles, expected size {} "
                                   "bytes (84 + 50 * {}), actual size {} bytes{}",
                                   name, count, expected, count, bytes.size(), why));
    throw StlError(fmt::format("{}: binary STL size mismatch: the header declares {} triangles, expected size {} "
                               "bytes (84 + 50 * {}), actual size {} bytes ({} too many){}",
                               name, count, expected, count, bytes.size(), bytes.size() - expected, why));
}

StlMesh checked_nonempty(StlMesh mesh, const std::string& name) {
    if (mesh.triangles.empty()) {
        if (mesh.dropped_degenerate > 0)
            throw StlError(fmt::format("{}: empty mesh: all {} triangles are degenerate (zero area)", name,
                                       mesh.dropped_degenerate));
        throw StlError(fmt::format("{}: empty mesh: no triangles", name));
    }
    return mesh;
}

StlMesh parse_ascii(std::string_view bytes, const std::string& name) {
    std::string_view text = bytes;
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // on line 1, numbering unchanged
    return checked_nonempty(AsciiParser(text, name).parse(), name);
}

}  // namespace

StlMesh parse_stl(std::string_view bytes, const std::string& name) {
    if (bytes.empty()) throw StlError(fmt::format("{}: empty file", name));
    const bool solid = starts_with_solid(bytes);
    const bool has_header = bytes.size() >= kBinaryPrefix;

    if (has_header && binary_size(bytes) == bytes.size()) {
        std::optional<StlError> binary_error;
        try {
            return checked_nonempty(parse_binary(bytes, name), name);
        } catch (const StlError& e) {
            binary_error = e;
        }
        if (solid && !looks_binary(bytes)) {  // a text file whose size happens to fit its "count"
            try {
                return parse_ascii(bytes, name);
            } catch (const StlError&) {
            }
        }
        throw *binary_error;
    }

    if (solid) {
        if (!has_header || !looks_binary(bytes)) return parse_ascii(bytes, name);
        try {
            return parse_ascii(bytes, name);
        } catch (const StlError&) {
            throw_binary_size(bytes, name, true);
        }
    }
    if (!has_header)
        throw StlError(fmt::format("{}: not an STL file: it does not begin with 'solid' (ASCII STL) and its {} "
                                   "bytes are fewer than the 84 of a binary STL header",
                                   name, bytes.size()));
    throw_binary_size(bytes, name, false);
}

StlMesh read_stl(const std::string& path) {
    if (exists_but_not_regular(path))
        throw StlError(fmt::format("{}: not a regular file", path));
    errno = 0;
    const FileHandle file(std::fopen(path.c_str(), "rb"));
    if (!file) {
        const int err = errno;
        throw StlError(fmt::format("{}: cannot open: {}", path,
                                   err ? std::generic_category().message(err) : std::string("unknown error")));
    }
    std::string data;
    char buffer[1 << 16];
    while (true) {
        const std::size_t got = std::fread(buffer, 1, sizeof buffer, file.get());
        data.append(buffer, got);
        if (got < sizeof buffer) break;
    }
    if (std::ferror(file.get())) {
        const int err = errno;
        throw StlError(fmt::format("{}: read error: {}", path,
                                   err ? std::generic_category().message(err) : std::string("unknown error")));
    }
    return parse_stl(data, path);
}

std::vector<WallDef> mesh_to_walls(const StlMesh& mesh, int material, const std::string& name_prefix, double scale,
                                   const Vec3& offset) {
    if (!std::isfinite(scale) || scale == 0.0)
        throw std::invalid_argument(fmt::format("{}: STL scale must be finite and non-zero, got {}", name_prefix, scale));
    if (!is_finite(offset))
        throw std::invalid_argument(fmt::format("{}: STL offset must be finite", name_prefix));
    std::vector<WallDef> walls;
    walls.reserve(mesh.triangles.size());
    for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
        std::vector<Vec3> v;
        v.reserve(3);
        for (const Vec3& p : mesh.triangles[k]) v.push_back(scale * p + offset);
        WallDef w = WallDef::polygon(std::move(v), material);
        w.name = fmt::format("{}#{}", name_prefix, k);
        if (auto err = validate(w); !err.empty())
            throw std::invalid_argument(fmt::format("wall '{}' from an STL triangle: {}", w.name, err));
        walls.push_back(std::move(w));
    }
    return walls;
}

}  // namespace demmat::io
