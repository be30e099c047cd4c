#pragma once
// Serialisation of plain data for checkpoints, streamed: a writer hands its bytes to a sink in
// blocks and a reader takes them from a source as it needs them, so a checkpoint of a million
// particles (hundreds of MB) is never held in memory a second time beside the world it
// describes. Values are written in the machine's byte order; the checkpoint header records it
// and refuses a file from a machine of the other order.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace demmat {

// FNV-1a, 64 bits, fed in pieces.
class Fnv1a64 {
public:
    void add(const unsigned char* data, std::size_t size) {
        for (std::size_t i = 0; i < size; ++i) {
            hash_ ^= data[i];
            hash_ *= 0x100000001b3ull;
        }
    }
    std::uint64_t value() const { return hash_; }

private:
    std::uint64_t hash_ = 0xcbf29ce484222325ull;
};

class BinaryWriter {
public:
    // sink(data, size) stores the next size bytes (a file write); it throws on failure
    using Sink = std::function<void(const unsigned char*, std::size_t)>;
    explicit BinaryWriter(Sink sink) : sink_(std::move(sink)) { buffer_.reserve(kBlock); }

    template <class T>
    void put(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        write(reinterpret_cast<const unsigned char*>(&v), sizeof(T));
    }
    template <class T>
    void put_vector(const std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        put<std::uint64_t>(v.size());
        write(reinterpret_cast<const unsigned char*>(v.data()), v.size() * sizeof(T));
    }
    void put_raw(const void* data, std::size_t n) { write(static_cast<const unsigned char*>(data), n); }
    void put_string(const std::string& s) {
        put<std::uint64_t>(s.size());
        write(reinterpret_cast<const unsigned char*>(s.data()), s.size());
    }
    // Hands the buffered bytes to the sink; size() and checksum() then describe all of them.
    void flush() {
        if (!buffer_.empty()) sink_(buffer_.data(), buffer_.size());
        buffer_.clear();
    }
    std::uint64_t size() const { return size_; }
    std::uint64_t checksum() const { return checksum_.value(); }

private:
    static constexpr std::size_t kBlock = 1 << 16;
    void write(const unsigned char* data, std::size_t n) {
        checksum_.add(data, n);
        size_ += n;
        if (buffer_.size() + n <= kBlock) {
            buffer_.insert(buffer_.end(), data, data + n);
            return;
        }
        flush();  // a large block (a particle array) goes to the sink as it is
        if (n > 0) sink_(data, n);
    }
    Sink sink_;
    std::vector<unsigned char> buffer_;
    std::uint64_t size_ = 0;
    Fnv1a64 checksum_;
};

class BinaryReader {
public:
    // source(data, size) fills the next size bytes (a file read); it throws if they are not there
    using Source = std::function<void(unsigned char*, std::size_t)>;
    // size: how many bytes the source holds; no read goes past it
    BinaryReader(Source source, std::uint64_t size) : source_(std::move(source)), size_(size) {}

    template <class T>
    T get() {
        static_assert(std::is_trivially_copyable_v<T>);
        T v;
        read(reinterpret_cast<unsigned char*>(&v), sizeof(T));
        return v;
    }
    template <class T>
    void get_vector(std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto n = get<std::uint64_t>();
        // checked before anything is allocated: a corrupt length cannot ask for more than is there
        if (n > (size_ - at_) / sizeof(T)) throw std::runtime_error("checkpoint: truncated or corrupt array");
        v.resize(static_cast<std::size_t>(n));
        read(reinterpret_cast<unsigned char*>(v.data()), v.size() * sizeof(T));
    }
    // The elements [first, first + count) of an array put_vector wrote, the others read past
    // (a rank takes its slice of a checkpoint's particles without holding the whole array).
    template <class T>
    void get_vector_slice(std::vector<T>& v, std::uint64_t first, std::uint64_t count) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto n = get<std::uint64_t>();
        if (n > (size_ - at_) / sizeof(T) || first > n || count > n - first)
            throw std::runtime_error("checkpoint: truncated or corrupt array");
        skip(first * sizeof(T));
        v.resize(static_cast<std::size_t>(count));
        read(reinterpret_cast<unsigned char*>(v.data()), v.size() * sizeof(T));
        skip((n - first - count) * sizeof(T));
    }
    void skip(std::uint64_t n) {
        unsigned char scratch[1 << 14];
        while (n > 0) {
            const auto k = static_cast<std::size_t>(std::min<std::uint64_t>(n, sizeof scratch));
            read(scratch, k);
            n -= k;
        }
    }
    std::string get_string() {
        const auto n = get<std::uint64_t>();
        if (n > size_ - at_) throw std::runtime_error("checkpoint: truncated or corrupt data");
        std::string s(static_cast<std::size_t>(n), '\0');
        read(reinterpret_cast<unsigned char*>(s.data()), s.size());
        return s;
    }
    bool done() const { return at_ == size_; }
    std::uint64_t remaining() const { return size_ - at_; }

private:
    void read(unsigned char* data, std::size_t n) {
        if (n > size_ - at_) throw std::runtime_error("checkpoint: truncated or corrupt data");
        if (n > 0) source_(data, n);
        at_ += n;
    }
    Source source_;
    std::uint64_t size_, at_ = 0;
};

}  // namespace demmat
