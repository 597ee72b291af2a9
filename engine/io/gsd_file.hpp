// gsd_file.hpp: an append-only writer of GSD files (the General Simulation Data format of
// HOOMD-blue, file layer 2.0), written from its published specification: a 256-byte header,
// an index of 32-byte entries (frame, N, location, M, name id, type) sorted by frame then name,
// a name list, and the data chunks.  A frame's chunks are appended, then its index entries are
// written in one write, so a killed writer leaves whole frames; when the index fills, a twice
// larger one is written at the end and the header points to it.  Reopening for a resume keeps
// the first frames and drops the rest.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace io {

// One chunk of a frame: `name` from the file's name list, an N x M array of `type`.
struct GsdChunk {
    enum Type : std::uint8_t { uint8 = 1, uint32 = 3, uint64 = 4, int8 = 5, float32 = 9, float64 = 10 };
    std::string name;
    Type type = uint8;
    std::uint64_t n = 0;
    std::uint32_t m = 1;
    std::string bytes;   // n * m values, little-endian as in memory
};

class GsdFile {
public:
    // A new file at `path` (truncated) of schema `schema` (version 0xaaaabbbb) whose frames use
    // the chunk names `names`, or, with `keep_frames` >= 0, the existing one cut back to its
    // first keep_frames frames.  Throws model::Error naming the file and the reason.
    GsdFile(const std::string& path, const std::vector<std::string>& names, const std::string& schema,
            std::uint32_t schema_version, long keep_frames = -1);
    ~GsdFile();
    GsdFile(const GsdFile&) = delete;
    GsdFile& operator=(const GsdFile&) = delete;

    // Appends one frame; its chunks' names must be in the name list.
    void append(const std::vector<GsdChunk>& chunks);
    std::uint64_t frames() const { return frames_; }

private:
    struct Entry {
        std::uint64_t frame, n;
        std::int64_t location;
        std::uint32_t m;
        std::uint16_t id;
        std::uint8_t type, flags;
    };
    static_assert(sizeof(Entry) == 32);

    std::string path_;
    int fd_ = -1;
    std::vector<std::string> names_;
    std::vector<Entry> entries_;
    std::uint64_t index_location_ = 0, index_capacity_ = 0, end_ = 0, frames_ = 0;

    void create(const std::string& schema, std::uint32_t schema_version);
    void reopen(long keep_frames);
    void write_at(std::uint64_t offset, const void* data, std::size_t size);
    void write_header_index_fields();
    std::uint16_t id_of(const std::string& name) const;
};

}  // namespace io
