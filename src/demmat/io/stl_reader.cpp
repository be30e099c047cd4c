// STL reader: ASCII and binary STL triangle meshes to one mesh wall, read a block at a time. Formats, the detection rule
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
#include <limits>
#include <memory>
#include <optional>
#include <system_error>

#include <sys/stat.h>

#include "demmat/geometry/mesh_builder.hpp"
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

// The bytes of a file or of a buffer, read a block at a time: a file is never held whole in
// memory (a 100 MB STL would otherwise be read into a buffer as large, plus its growth).
class ByteSource {
public:
    virtual ~ByteSource() = default;
    virtual std::uint64_t size() const = 0;
    // Up to n bytes from offset into out; fewer only at the end.
    virtual std::size_t read(std::uint64_t offset, char* out, std::size_t n) = 0;
};

class MemorySource final : public ByteSource {
public:
    explicit MemorySource(std::string_view bytes) : bytes_(bytes) {}
    std::uint64_t size() const override { return bytes_.size(); }
    std::size_t read(std::uint64_t offset, char* out, std::size_t n) override {
        if (offset >= bytes_.size()) return 0;
        const std::size_t got = std::min<std::size_t>(n, bytes_.size() - static_cast<std::size_t>(offset));
        std::memcpy(out, bytes_.data() + offset, got);
        return got;
    }

private:
    std::string_view bytes_;
};

class FileSource final : public ByteSource {
public:
    FileSource(std::FILE* file, std::uint64_t size, const std::string& name) : file_(file), size_(size), name_(name) {}
    std::uint64_t size() const override { return size_; }
    std::size_t read(std::uint64_t offset, char* out, std::size_t n) override {
        if (offset >= size_) return 0;
        n = static_cast<std::size_t>(std::min<std::uint64_t>(n, size_ - offset));
        errno = 0;
        if (offset != position_ && fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0) fail();
        const std::size_t got = std::fread(out, 1, n, file_);
        if (got < n && std::ferror(file_)) fail();
        position_ = offset + got;
        return got;
    }

private:
    [[noreturn]] void fail() const {
        const int err = errno;
        throw StlError(fmt::format("{}: read error: {}", name_,
                                   err ? std::generic_category().message(err) : std::string("unknown error")));
    }
    std::FILE* file_;
    std::uint64_t size_;
    std::uint64_t position_ = 0;
    const std::string& name_;
};

constexpr std::size_t kBlock = 1 << 16;

// Control bytes that no text file holds (tab, newlines, vertical tab and form feed aside).
bool looks_binary(ByteSource& src) {
    std::string block(kBlock, '\0');
    for (std::uint64_t at = 0; at < src.size();) {
        const std::size_t got = src.read(at, block.data(), block.size());
        if (got == 0) break;
        at += got;
        const bool binary = std::any_of(block.begin(), block.begin() + static_cast<std::ptrdiff_t>(got), [](char ch) {
            const auto c = static_cast<unsigned char>(ch);
            return (c < 0x20 && !is_space(ch)) || c == 0x7f;
        });
        if (binary) return true;
    }
    return false;
}

// First word, after an optional byte order mark and whitespace, is "solid".
bool starts_with_solid(ByteSource& src) {
    std::string block(kBlock, '\0');
    std::uint64_t at = 0;
    std::size_t got = src.read(0, block.data(), block.size());
    std::size_t k = std::string_view(block.data(), got).substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
    while (true) {  // whitespace may run past a block
        while (k < got && is_space(block[k])) ++k;
        if (k < got || got == 0) break;
        at += got;
        got = src.read(at, block.data(), block.size());
        k = 0;
    }
    char word[6] = {};
    const std::size_t n = src.read(at + k, word, sizeof word);
    if (n < 5 || !iequals(std::string_view(word, 5), "solid")) return false;
    return n == 5 || is_space(word[5]);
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

// The lines of a source, one at a time, from a buffer of a block or two: a line is a view
// into that buffer, valid until the next call. A line longer than kMaxLine is an error (no STL
// statement comes near it), which bounds the buffer whatever the input.
class LineReader {
public:
    static constexpr std::size_t kMaxLine = 1 << 20;
    LineReader(ByteSource& src, const std::string& name) : src_(src), name_(name) {
        fill();
        if (std::string_view(buffer_).substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // on line 1, numbering unchanged
    }
    // false at the end of the input
    bool next(std::string_view& line, std::size_t line_number) {
        while (true) {
            const std::size_t end = buffer_.find('\n', pos_);
            if (end != std::string::npos) {
                line = std::string_view(buffer_).substr(pos_, end - pos_);
                pos_ = end + 1;
                return true;
            }
            if (buffer_.size() - pos_ > kMaxLine)
                throw StlError(fmt::format("{}:{}: line longer than {} bytes", name_, line_number, kMaxLine));
            if (at_ >= src_.size()) {
                if (pos_ >= buffer_.size()) return false;
                line = std::string_view(buffer_).substr(pos_);
                pos_ = buffer_.size();
                return true;
            }
            buffer_.erase(0, pos_);
            pos_ = 0;
            fill();
        }
    }

private:
    void fill() {
        const std::size_t old = buffer_.size();
        buffer_.resize(old + kBlock);
        const std::size_t got = src_.read(at_, buffer_.data() + old, kBlock);
        buffer_.resize(old + got);
        at_ += got;
        if (got == 0) at_ = src_.size();  // a file that shrank while read ends here
    }

    ByteSource& src_;
    const std::string& name_;
    std::string buffer_;
    std::size_t pos_ = 0;
    std::uint64_t at_ = 0;
};

class AsciiParser {
public:
    AsciiParser(ByteSource& src, const std::string& name) : lines_(src, name), name_(name) {}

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
        std::string_view raw;
        while (lines_.next(raw, line_ + 1)) {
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

    LineReader lines_;
    const std::string& name_;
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

// The size a binary file should have by its header's count (prefix: the first 84 bytes).
std::uint64_t binary_size(std::string_view prefix) {
    return kBinaryPrefix + std::uint64_t{kBinaryRecord} * le32(prefix, kBinaryHeader);
}

std::string binary_name(std::string_view prefix) {
    std::string_view h = prefix.substr(0, kBinaryHeader);
    h = h.substr(0, h.find('\0'));
    h = trim(h);
    if (h.size() >= 5 && iequals(h.substr(0, 5), "solid") && (h.size() == 5 || is_space(h[5])))
        h = trim(h.substr(5));
    return std::string(h);
}

// Only called when src.size() == binary_size(prefix); records are read a block at a time.
StlMesh parse_binary(ByteSource& src, std::string_view prefix, const std::string& name) {
    StlMesh mesh;
    mesh.binary = true;
    mesh.solid_name = binary_name(prefix);
    const std::uint32_t count = le32(prefix, kBinaryHeader);
    mesh.triangles.reserve(count);
    constexpr std::uint32_t kRecords = 1024;
    std::string block(std::size_t{kRecords} * kBinaryRecord, '\0');
    for (std::uint32_t first = 0; first < count; first += kRecords) {
        const std::uint32_t n = std::min(kRecords, count - first);
        const std::size_t bytes = std::size_t{n} * kBinaryRecord;
        if (src.read(kBinaryPrefix + std::uint64_t{kBinaryRecord} * first, block.data(), bytes) != bytes)
            throw StlError(fmt::format("{}: binary STL ended early, at triangle {} of {} (did it change while read?)",
                                       name, first, count));
        const std::string_view records(block.data(), bytes);
        for (std::uint32_t r = 0; r < n; ++r) {
            const std::size_t at = std::size_t{kBinaryRecord} * r + 12;  // past the normal
            std::array<Vec3, 3> tri;
            for (std::size_t v = 0; v < 3; ++v) {
                const std::size_t p = at + 12 * v;
                const float x = lefloat(records, p), y = lefloat(records, p + 4), z = lefloat(records, p + 8);
                if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
                    throw StlError(fmt::format("{}: binary STL triangle {} (0-based) has a non-finite coordinate "
                                               "in vertex {}: ({}, {}, {})",
                                               name, first + r, v, x, y, z));
                tri[v] = {double{x}, double{y}, double{z}};
            }
            add_triangle(mesh, tri);
        }
    }
    return mesh;
}

[[noreturn]] void throw_binary_size(std::string_view prefix, std::uint64_t size, const std::string& name,
                                    bool solid_with_binary) {
    const std::uint32_t count = le32(prefix, kBinaryHeader);
    const std::uint64_t expected = binary_size(prefix);
    const std::string why = solid_with_binary ? " (it begins with 'solid' but holds binary data, so it is not ASCII STL)"
                                              : " (it does not begin with 'solid', so it is not ASCII STL)";
    if (size < expected)
        throw StlError(fmt::format("{}: truncated binary STL: the header declares {} triangles, expected size {} "
                                   "bytes (84 + 50 * {}), actual size {} bytes{}",
                                   name, count, expected, count, size, why));
    throw StlError(fmt::format("{}: binary STL size mismatch: the header declares {} triangles, expected size {} "
                               "bytes (84 + 50 * {}), actual size {} bytes ({} too many){}",
                               name, count, expected, count, size, size - expected, why));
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

StlMesh parse_ascii(ByteSource& src, const std::string& name) {
    return checked_nonempty(AsciiParser(src, name).parse(), name);
}

StlMesh parse_source(ByteSource& src, const std::string& name) {
    const std::uint64_t size = src.size();
    if (size == 0) throw StlError(fmt::format("{}: empty file", name));
    const bool solid = starts_with_solid(src);
    const bool has_header = size >= kBinaryPrefix;
    std::string prefix(kBinaryPrefix, '\0');
    if (has_header && src.read(0, prefix.data(), kBinaryPrefix) != kBinaryPrefix)
        throw StlError(fmt::format("{}: ended while its header was read (did it change while read?)", name));

    if (has_header && binary_size(prefix) == size) {
        std::optional<StlError> binary_error;
        try {
            return checked_nonempty(parse_binary(src, prefix, name), name);
        } catch (const StlError& e) {
            binary_error = e;
        }
        if (solid && !looks_binary(src)) {  // a text file whose size happens to fit its "count"
            try {
                return parse_ascii(src, name);
            } catch (const StlError&) {
            }
        }
        throw *binary_error;
    }

    if (solid) {
        if (!has_header || !looks_binary(src)) return parse_ascii(src, name);
        try {
            return parse_ascii(src, name);
        } catch (const StlError&) {
            throw_binary_size(prefix, size, name, true);
        }
    }
    if (!has_header)
        throw StlError(fmt::format("{}: not an STL file: it does not begin with 'solid' (ASCII STL) and its {} "
                                   "bytes are fewer than the 84 of a binary STL header",
                                   name, size));
    throw_binary_size(prefix, size, name, false);
}

}  // namespace

StlMesh parse_stl(std::string_view bytes, const std::string& name) {
    MemorySource src(bytes);
    return parse_source(src, name);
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
    struct stat st {};
    if (fstat(fileno(file.get()), &st) != 0 || !S_ISREG(st.st_mode))
        throw StlError(fmt::format("{}: not a regular file", path));
    FileSource src(file.get(), static_cast<std::uint64_t>(st.st_size), path);
    return parse_source(src, path);
}

namespace {

void check_transform(const std::string& name, double scale, const Vec3& offset) {
    if (!std::isfinite(scale) || scale == 0.0)
        throw std::invalid_argument(fmt::format("{}: STL scale must be finite and non-zero, got {}", name, scale));
    if (!is_finite(offset)) throw std::invalid_argument(fmt::format("{}: STL offset must be finite", name));
}

}  // namespace

std::vector<std::vector<Vec3>> mesh_polygons(const StlMesh& mesh, const std::string& name, double scale,
                                             const Vec3& offset) {
    check_transform(name, scale, offset);
    std::vector<std::vector<Vec3>> out;
    out.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) out.push_back({scale * t[0] + offset, scale * t[1] + offset, scale * t[2] + offset});
    return out;
}

WallDef mesh_to_wall(StlMesh mesh, int material, const std::string& name, double scale, const Vec3& offset) {
    check_transform(name, scale, offset);
    const double inf = std::numeric_limits<double>::infinity();
    Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
    for (const auto& t : mesh.triangles)
        for (const Vec3& v : t) {
            const Vec3 p = scale * v + offset;
            lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
            hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
        }
    MeshBuilder builder(lo, hi);
    for (const auto& t : mesh.triangles) {
        const Vec3 v[3] = {scale * t[0] + offset, scale * t[1] + offset, scale * t[2] + offset};
        builder.add(v, 3);
    }
    mesh.triangles = {};  // freed before the mesh's topology and grid are built
    WallDef w;
    try {
        // a triangle smaller than the weld tolerance collapses once welded: it is left out, as
        // the reader leaves out the degenerate ones
        w = WallDef::from_mesh(std::move(builder).build(true), material);
    } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(fmt::format("wall '{}' from an STL mesh: {}", name, e.what()));
    }
    w.name = name;
    return w;
}

}  // namespace demmat::io
