#pragma once
// What the readers of input files (scenarios, particle CSVs, STL meshes, checkpoints) share:
// only regular files are read, since a pipe or a device (/dev/zero, say) would be read for ever
// and a directory opens without error; a C file handle that closes itself; a whole-file reader
// with a size cap; and the cut applied to any piece of input echoed in an error message.
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <sys/stat.h>
#include <unistd.h>

namespace demmat::io {

// True when something is at path but it is not a regular file (a missing file is left to the
// open that follows, whose error names it).
inline bool exists_but_not_regular(const std::string& path) {
    std::error_code ec;
    return std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec);
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using FileHandle = std::unique_ptr<std::FILE, FileCloser>;

// A piece of input as an error message shows it: at most `keep` bytes (cut back to a whole
// UTF-8 character), then "... (N bytes)" when it was longer, and control characters written
// as \xNN (a terminal would act on them). A 50 MB CSV field or TOML string would otherwise be
// printed whole.
inline std::string clipped(std::string_view text, std::size_t keep = 60) {
    std::size_t n = std::min(text.size(), keep);
    while (n < text.size() && n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0) == 0x80) --n;  // not inside a character
    std::string out;
    for (const char c : text.substr(0, n)) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u == 0x7f) out += fmt::format("\\x{:02x}", static_cast<unsigned>(u));
        else out += c;
    }
    if (n < text.size()) out += fmt::format("... ({} bytes)", text.size());
    return out;
}

// Why read_regular_file refused a file: what() is "PATH: REASON", reason() the part after it
// (for callers that name the file themselves, as ScenarioError does).
class InputFileError : public std::runtime_error {
public:
    InputFileError(const std::string& path, const std::string& reason)
        : std::runtime_error(path + ": " + reason), path_(path), reason_(reason) {}
    const std::string& path() const { return path_; }
    const std::string& reason() const { return reason_; }

private:
    std::string path_, reason_;
};

// Sizes in messages: "64 MiB", "1.5 KiB", "10 bytes".
inline std::string describe_size(std::uintmax_t bytes) {
    if (bytes >= (1u << 20) && bytes % (1u << 20) == 0) return fmt::format("{} MiB", bytes >> 20);
    if (bytes >= (1u << 20)) return fmt::format("{:.1f} MiB", static_cast<double>(bytes) / (1u << 20));
    if (bytes >= (1u << 10)) return fmt::format("{:.1f} KiB", static_cast<double>(bytes) / (1u << 10));
    return fmt::format("{} bytes", bytes);
}

// The whole content of the regular file at path, of at most max_bytes bytes. Throws
// InputFileError when the file is missing or unreadable, is not a regular file (a directory,
// FIFO, socket or device: refused from stat() alone, before any open, since opening a FIFO
// with no writer blocks and opening some devices acts on them) or holds more than max_bytes
// (counted as read, so a file that grows, or a /proc file whose size says 0, is bounded too).
inline std::string read_regular_file(const std::string& path, std::uintmax_t max_bytes) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        throw InputFileError(path, fmt::format("cannot read the file: {}", std::strerror(errno)));
    if (!S_ISREG(st.st_mode))
        throw InputFileError(path, fmt::format("not a regular file (a {}): expected a text file",
                                               S_ISDIR(st.st_mode)    ? "directory"
                                               : S_ISFIFO(st.st_mode) ? "FIFO"
                                               : S_ISSOCK(st.st_mode) ? "socket"
                                                                      : "device"));
    const auto too_large = [&](std::uintmax_t size, const char* qualifier) {
        return InputFileError(path, fmt::format("holds {}{} bytes, more than the limit of {} ({} bytes)", qualifier, size,
                                                describe_size(max_bytes), max_bytes));
    };
    if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
        throw too_large(static_cast<std::uintmax_t>(st.st_size), "");
    // O_NONBLOCK: should the path have been replaced by a FIFO since the stat, the open returns
    // at once and the fstat below refuses it
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) throw InputFileError(path, fmt::format("cannot open the file: {}", std::strerror(errno)));
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
        throw InputFileError(path, "not a regular file (it changed while being opened): expected a text file");
    std::string text;
    text.reserve(static_cast<std::size_t>(st.st_size));
    char buffer[1 << 16];
    for (;;) {
        const ssize_t n = ::read(fd, buffer, sizeof buffer);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw InputFileError(path, fmt::format("cannot read the file: {}", std::strerror(errno)));
        if (n == 0) break;
        if (text.size() + static_cast<std::size_t>(n) > max_bytes)
            throw too_large(text.size() + static_cast<std::size_t>(n), "at least ");
        text.append(buffer, static_cast<std::size_t>(n));
    }
    return text;
}

}  // namespace demmat::io
