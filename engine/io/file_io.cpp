#include "engine/io/file_io.hpp"

#include "engine/model/error.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace io {

std::string system_reason()
{
    return std::strerror(errno);
}

void write_all(int fd, const char* data, std::size_t size, const std::string& path)
{
    while (size > 0) {
        const ssize_t k = ::write(fd, data, size);
        if (k < 0) {
            if (errno == EINTR) continue;
            throw model::Error("write to " + path + " failed: " + system_reason());
        }
        data += k;
        size -= static_cast<std::size_t>(k);
    }
}

void write_durably(const std::string& path, const std::string& bytes)
{
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw model::Error("cannot write " + path + ": " + system_reason());
    std::string failure;
    try {
        write_all(fd, bytes.data(), bytes.size(), path);
    } catch (const model::Error& e) {
        failure = e.what();
    }
    if (failure.empty() && ::fsync(fd) != 0) failure = "flush of " + path + " failed: " + system_reason();
    if (::close(fd) != 0 && failure.empty()) failure = "write to " + path + " failed: " + system_reason();
    if (!failure.empty()) {
        ::unlink(path.c_str());
        throw model::Error(failure);
    }
}

std::string file_bytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw model::Error(path + ": cannot open for reading");
    std::ostringstream bytes;
    bytes << in.rdbuf();
    if (in.bad()) throw model::Error(path + ": read failed: " + system_reason());
    return bytes.str();
}

void write_file_atomically(const std::string& path, const std::string& text)
{
    const std::string tmp = path + ".tmp";
    write_durably(tmp, text);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string reason = system_reason();
        ::unlink(tmp.c_str());
        throw model::Error("cannot rename " + tmp + " to " + path + ": " + reason);
    }
}

AppendFile::~AppendFile()
{
    if (fd_ >= 0) ::close(fd_);
}

void AppendFile::open(const std::string& path, bool truncate)
{
    if (fd_ >= 0) ::close(fd_);
    path_ = path;
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | O_APPEND | (truncate ? O_TRUNC : 0), 0644);
    if (fd_ < 0) throw model::Error("cannot " + std::string(truncate ? "write " : "append to ") + path + ": " + system_reason());
}

void AppendFile::append(const std::string& record)
{
    write_all(fd_, record.data(), record.size(), path_);
}

std::uint64_t AppendFile::size() const
{
    struct stat st {};
    if (fd_ < 0 || ::fstat(fd_, &st) != 0) return 0;
    return static_cast<std::uint64_t>(st.st_size);
}

}  // namespace io
