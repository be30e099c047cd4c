#include "demmat/io/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <unistd.h>

namespace demmat::io {

AtomicFile::AtomicFile(std::string path)
    : path_(std::move(path)), temp_path_(fmt::format("{}.tmp.{}", path_, static_cast<long>(::getpid()))) {
    file_ = std::fopen(temp_path_.c_str(), "wb");
    if (file_ == nullptr)
        throw std::runtime_error(fmt::format("cannot open '{}' for writing (temporary file for '{}'): {}",
                                             temp_path_, path_, std::strerror(errno)));
}

AtomicFile::~AtomicFile() {
    if (finished_) return;
    if (file_ != nullptr) std::fclose(file_);
    std::remove(temp_path_.c_str());
}

void AtomicFile::fail(const char* what) {
    const int err = errno;
    if (file_ != nullptr) {
        std::fclose(file_);
        file_ = nullptr;
    }
    std::remove(temp_path_.c_str());
    finished_ = true;  // the temporary file is gone: nothing left for the destructor
    throw std::runtime_error(fmt::format("writing '{}' failed: {}: {}", path_, what, std::strerror(err)));
}

void AtomicFile::write(const void* data, std::size_t bytes) {
    if (file_ == nullptr) throw std::logic_error(fmt::format("AtomicFile '{}': write after commit or a failed write", path_));
    if (bytes == 0) return;
    if (std::fwrite(data, 1, bytes, file_) != bytes) fail("fwrite");
}

void AtomicFile::overwrite(std::size_t offset, const void* data, std::size_t bytes) {
    if (file_ == nullptr) throw std::logic_error(fmt::format("AtomicFile '{}': write after commit or a failed write", path_));
    if (std::fseek(file_, static_cast<long>(offset), SEEK_SET) != 0) fail("fseek");
    if (std::fwrite(data, 1, bytes, file_) != bytes) fail("fwrite");
    if (std::fseek(file_, 0, SEEK_END) != 0) fail("fseek");
}

void AtomicFile::commit() {
    if (file_ == nullptr) throw std::logic_error(fmt::format("AtomicFile '{}': commit after commit or a failed write", path_));
    if (std::fflush(file_) != 0) fail("fflush");
    // Without the sync a crash after the rename could leave the new name on an empty or
    // partial file (metadata may reach the disk before the data).
    if (::fsync(::fileno(file_)) != 0) fail("fsync");
    const int closed = std::fclose(file_);
    file_ = nullptr;
    if (closed != 0) fail("fclose");
    if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) fail("rename");
    finished_ = true;
}

void write_text_atomically(const std::string& path, std::string_view text) {
    AtomicFile file(path);
    file.print(text);
    file.commit();
}

}  // namespace demmat::io
