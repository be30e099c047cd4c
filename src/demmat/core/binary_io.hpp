#pragma once
// Little helpers to serialise plain data into a byte buffer and back, for checkpoints. Values
// are written in the machine's byte order; the checkpoint header records it and refuses a
// file from a machine of the other order.
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace demmat {

class BinaryWriter {
public:
    template <class T>
    void put(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto* b = reinterpret_cast<const unsigned char*>(&v);
        bytes_.insert(bytes_.end(), b, b + sizeof(T));
    }
    template <class T>
    void put_vector(const std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        put<std::uint64_t>(v.size());
        const auto* b = reinterpret_cast<const unsigned char*>(v.data());
        bytes_.insert(bytes_.end(), b, b + v.size() * sizeof(T));
    }
    void put_string(const std::string& s) {
        put<std::uint64_t>(s.size());
        bytes_.insert(bytes_.end(), s.begin(), s.end());
    }
    const std::vector<unsigned char>& bytes() const { return bytes_; }

private:
    std::vector<unsigned char> bytes_;
};

class BinaryReader {
public:
    BinaryReader(const unsigned char* data, std::size_t size) : data_(data), size_(size) {}
    template <class T>
    T get() {
        static_assert(std::is_trivially_copyable_v<T>);
        need(sizeof(T));
        T v;
        std::memcpy(&v, data_ + at_, sizeof(T));
        at_ += sizeof(T);
        return v;
    }
    template <class T>
    void get_vector(std::vector<T>& v) {
        const auto n = get<std::uint64_t>();
        if (n > (size_ - at_) / sizeof(T)) throw std::runtime_error("checkpoint: truncated or corrupt array");
        v.resize(static_cast<std::size_t>(n));
        std::memcpy(v.data(), data_ + at_, v.size() * sizeof(T));
        at_ += v.size() * sizeof(T);
    }
    std::string get_string() {
        const auto n = get<std::uint64_t>();
        need(static_cast<std::size_t>(n));
        std::string s(reinterpret_cast<const char*>(data_ + at_), static_cast<std::size_t>(n));
        at_ += static_cast<std::size_t>(n);
        return s;
    }
    bool done() const { return at_ == size_; }

private:
    void need(std::size_t n) const {
        if (n > size_ - at_) throw std::runtime_error("checkpoint: truncated or corrupt data");
    }
    const unsigned char* data_;
    std::size_t size_, at_ = 0;
};

}  // namespace demmat
