#pragma once
// Output files that are either complete or absent. Each file is written to a temporary name
// next to its destination and renamed onto it once flushed and synced: rename within one
// directory is atomic on POSIX, so a reader (ParaView polling a running simulation, a restart
// after a crash) never sees a half-written file, only the previous version or the new one.
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace demmat::io {

class AtomicFile {
public:
    // The temporary name carries the process id so that two processes writing the same path
    // do not interleave into one temporary file (the last rename wins, each file complete).
    explicit AtomicFile(std::string path);
    ~AtomicFile();

    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    // nullptr once committed. Writing through it bypasses the checks of write(); commit()
    // still catches a failed stream through its flush and close.
    std::FILE* handle() { return file_; }
    const std::string& path() const { return path_; }
    const std::string& temp_path() const { return temp_path_; }

    void write(const void* data, std::size_t bytes);
    void print(std::string_view text) { write(text.data(), text.size()); }
    // Replaces bytes already written at `offset` (a header field known only at the end); later
    // writes go on at the end.
    void overwrite(std::size_t offset, const void* data, std::size_t bytes);

    // After a failure the temporary file is removed and the destination left as it was.
    void commit();

private:
    [[noreturn]] void fail(const char* what);

    std::string path_;
    std::string temp_path_;
    std::FILE* file_ = nullptr;
    bool finished_ = false;
};

void write_text_atomically(const std::string& path, std::string_view text);

}  // namespace demmat::io
