#pragma once
// What the readers of input files (particle CSVs, STL meshes, checkpoints) share: only regular
// files are read, since a pipe or a device (/dev/zero, say) would be read for ever and a
// directory opens without error; and a C file handle that closes itself.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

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

}  // namespace demmat::io
