// file_io.hpp: the run folder's writes, with the system's reason in every error ("write to
// RUN/timeseries.tsv failed: No space left on device").  Whole files go to a temporary name,
// are flushed to disk and renamed, so a reader sees the old file or the new one; a failed
// write removes its temporary file.
#pragma once

#include <cstdint>
#include <string>

namespace io {

// strerror of the current errno.
std::string system_reason();

// Writes all of data to fd; throws model::Error naming path and the reason.
void write_all(int fd, const char* data, std::size_t size, const std::string& path);

// path written whole and fsync'ed; on failure it is removed and model::Error names the reason.
void write_durably(const std::string& path, const std::string& bytes);

// The whole file; throws model::Error naming path and the reason.
std::string file_bytes(const std::string& path);

// path.tmp written durably, then renamed to path.
void write_file_atomically(const std::string& path, const std::string& text);

// A file written by appending whole records, each with one write(2), so a kill leaves at most
// one torn last record.
class AppendFile {
public:
    AppendFile() = default;
    AppendFile(const AppendFile&) = delete;
    AppendFile& operator=(const AppendFile&) = delete;
    ~AppendFile();
    // truncate: start empty; otherwise append to what is there.
    void open(const std::string& path, bool truncate);
    bool is_open() const { return fd_ >= 0; }
    void append(const std::string& record);
    std::uint64_t size() const;

private:
    int fd_ = -1;
    std::string path_;
};

}  // namespace io
