#include "engine/io/run_lock.hpp"

#include "engine/io/file_io.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>

namespace io {

namespace {

std::string holder_of(int fd)
{
    char buf[256] = {};
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    std::string text(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    return text.empty() ? "another process" : text;
}

}  // namespace

RunFolderLock::RunFolderLock(const std::string& dir)
{
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw model::Error("cannot create run folder " + dir + ": " + ec.message());
    const std::string path = dir + "/" + run_lock_name;
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw model::Error("cannot open " + path + ": " + system_reason());
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        const std::string holder = holder_of(fd_);
        ::close(fd_);
        fd_ = -1;
        if (err == EWOULDBLOCK)
            throw RunFolderBusy("run folder " + dir + " is in use by " + holder +
                                "; nothing was changed: wait for that run to end, or choose another --out");
        errno = err;
        throw model::Error("cannot lock " + path + ": " + system_reason());
    }
    char host[256] = {};
    if (::gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
    const std::string who = "pid " + std::to_string(::getpid()) + " on " + (host[0] ? host : "an unknown host") + "\n";
    // Only for the message of a refused process: a full disk must not stop the owner.
    if (::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, who.data(), who.size(), 0) < 0) errno = 0;
}

RunFolderLock::~RunFolderLock()
{
    if (fd_ >= 0) ::close(fd_);   // closing the last descriptor releases the lock
}

}  // namespace io
