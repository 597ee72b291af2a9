// binary_stream.hpp: little helpers to write and read plain binary records (checkpoints).
// Values are stored in the machine's native layout: a checkpoint is for resuming on the same
// kind of machine, not an exchange format.  Every read is bounds-checked and a short or
// inconsistent record throws model::Error naming the source and the section being read.
#pragma once

#include "engine/model/error.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace io {

// FNV-1a over 8-byte words (then the tail bytes): fast enough for tens of megabytes.
inline std::uint64_t fnv1a64(const char* data, std::size_t size)
{
    std::uint64_t h = 14695981039346656037ull;
    std::size_t k = 0;
    for (; k + 8 <= size; k += 8) {
        std::uint64_t w;
        std::memcpy(&w, data + k, 8);
        h = (h ^ w) * 1099511628211ull;
    }
    for (; k < size; ++k) h = (h ^ static_cast<unsigned char>(data[k])) * 1099511628211ull;
    return h;
}

// Appends to a caller's buffer, so a buffer reused across checkpoints keeps its capacity (a
// fresh multi-megabyte string costs more in page faults than the copying itself).
class BinaryWriter {
public:
    explicit BinaryWriter(std::string& buffer) : buf_(buffer) {}
    template <class T>
    void put(const T& v)
    {
        static_assert(std::is_arithmetic_v<T>);
        buf_.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    void tag(const char (&t)[5]) { buf_.append(t, 4); }
    template <class T>
    void put(const std::vector<T>& v)
    {
        static_assert(std::is_arithmetic_v<T>);
        put<std::uint64_t>(v.size());
        buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    }
    void put(const std::string& s)
    {
        put<std::uint64_t>(s.size());
        buf_.append(s);
    }
    template <class Derived>
    void put_matrix(const Eigen::PlainObjectBase<Derived>& m)
    {
        put<std::int64_t>(m.rows());
        put<std::int64_t>(m.cols());
        buf_.append(reinterpret_cast<const char*>(m.data()), static_cast<std::size_t>(m.size()) * sizeof(double));
    }
    std::string& bytes() { return buf_; }

private:
    std::string& buf_;
};

class BinaryReader {
public:
    BinaryReader(const char* data, std::size_t size, std::string source)
        : data_(data), size_(size), source_(std::move(source))
    {
    }
    void section(const char* name) { section_ = name; }
    void expect_tag(const char (&t)[5])
    {
        need(4);
        if (std::memcmp(data_ + at_, t, 4) != 0)
            fail(std::string("section ") + t + " expected at byte " + std::to_string(at_));
        at_ += 4;
        section_ = t;
    }
    template <class T>
    T get()
    {
        static_assert(std::is_arithmetic_v<T>);
        need(sizeof(T));
        T v;
        std::memcpy(&v, data_ + at_, sizeof v);
        at_ += sizeof v;
        return v;
    }
    template <class T>
    void get(std::vector<T>& v, std::uint64_t max_size)
    {
        const auto n = get<std::uint64_t>();
        if (n > max_size) fail("array of " + std::to_string(n) + " entries (at most " + std::to_string(max_size) + ")");
        need(n * sizeof(T));
        v.resize(n);
        std::memcpy(v.data(), data_ + at_, n * sizeof(T));
        at_ += n * sizeof(T);
    }
    std::string get_string()
    {
        const auto n = get<std::uint64_t>();
        need(n);
        std::string s(data_ + at_, n);
        at_ += n;
        return s;
    }
    // rows/cols < 0 accept any size along that axis.
    template <class Derived>
    void get_matrix(Eigen::PlainObjectBase<Derived>& m, std::int64_t rows, std::int64_t cols)
    {
        const auto r = get<std::int64_t>(), c = get<std::int64_t>();
        if (r < 0 || c < 0 || (rows >= 0 && r != rows) || (cols >= 0 && c != cols))
            fail("matrix of " + std::to_string(r) + " x " + std::to_string(c) + " where " +
                 (rows >= 0 ? std::to_string(rows) : std::string("any")) + " x " +
                 (cols >= 0 ? std::to_string(cols) : std::string("any")) + " was expected");
        const auto bytes = static_cast<std::uint64_t>(r) * static_cast<std::uint64_t>(c) * sizeof(double);
        need(bytes);
        m.resize(r, c);
        std::memcpy(m.data(), data_ + at_, bytes);
        at_ += bytes;
    }
    bool done() const { return at_ == size_; }
    [[noreturn]] void fail(const std::string& why) const
    {
        throw model::Error(source_ + ": damaged checkpoint (" + (section_.empty() ? "" : "section " + section_ + ": ") + why +
                    ")");
    }

private:
    void need(std::uint64_t n) const
    {
        if (n > size_ - at_) fail("truncated: " + std::to_string(n) + " bytes needed at byte " + std::to_string(at_));
    }
    const char* data_;
    std::size_t size_;
    std::size_t at_ = 0;
    std::string source_, section_;
};

}  // namespace io
