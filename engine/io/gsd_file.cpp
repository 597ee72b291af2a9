#include "engine/io/gsd_file.hpp"

#include "engine/io/file_io.hpp"
#include "engine/model/error.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstring>

namespace io {

namespace {

constexpr std::uint64_t gsd_magic = 0x65DF65DF65DF65DFull;
constexpr std::uint32_t gsd_version = 2u << 16;   // file layer 2.0
constexpr std::uint64_t header_size = 256;
constexpr std::uint64_t first_index_capacity = 128;

struct Header {
    std::uint64_t magic, index_location, index_allocated_entries, namelist_location, namelist_allocated_entries;
    std::uint32_t schema_version, gsd_version;
    char application[64], schema[64], reserved[80];
};
static_assert(sizeof(Header) == header_size);

std::size_t type_size(std::uint8_t type)
{
    switch (type) {
    case GsdChunk::uint8: return 1;
    case GsdChunk::int8: return 1;
    case GsdChunk::uint32: return 4;
    case GsdChunk::uint64: return 8;
    case GsdChunk::float32: return 4;
    case GsdChunk::float64: return 8;
    default: return 0;
    }
}

// The name list as stored: names separated by 0 bytes, padded with 0 to whole 64-byte segments
// (a segment more than needed, so the list always ends with an empty name).
std::string name_list(const std::vector<std::string>& names)
{
    std::string list;
    for (const std::string& n : names) list += n + '\0';
    list.resize((list.size() / 64 + 1) * 64, '\0');
    return list;
}

}  // namespace

GsdFile::GsdFile(const std::string& path, const std::vector<std::string>& names, const std::string& schema,
                 std::uint32_t schema_version, long keep_frames)
    : path_(path), names_(names)
{
    if (names_.size() > 65535) throw model::Error(path_ + ": more than 65535 chunk names");
    fd_ = ::open(path.c_str(), keep_frames >= 0 ? O_RDWR | O_CLOEXEC : O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw model::Error("cannot open " + path_ + " for writing: " + system_reason());
    try {
        if (keep_frames >= 0) {
            reopen(keep_frames);
        } else {
            create(schema, schema_version);
        }
    } catch (...) {
        ::close(fd_);
        throw;
    }
}

GsdFile::~GsdFile()
{
    if (fd_ >= 0) ::close(fd_);
}

void GsdFile::write_at(std::uint64_t offset, const void* data, std::size_t size)
{
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t k = ::pwrite(fd_, p, size, static_cast<off_t>(offset));
        if (k < 0) {
            if (errno == EINTR) continue;
            throw model::Error("write to " + path_ + " failed: " + system_reason());
        }
        p += k;
        offset += static_cast<std::uint64_t>(k);
        size -= static_cast<std::size_t>(k);
    }
}

void GsdFile::create(const std::string& schema, std::uint32_t schema_version)
{
    Header h{};
    h.magic = gsd_magic;
    h.gsd_version = gsd_version;
    h.schema_version = schema_version;
    std::strncpy(h.application, "suspflow", sizeof h.application - 1);
    std::strncpy(h.schema, schema.c_str(), sizeof h.schema - 1);
    index_location_ = header_size;
    index_capacity_ = first_index_capacity;
    const std::string list = name_list(names_);
    h.index_location = index_location_;
    h.index_allocated_entries = index_capacity_;
    h.namelist_location = index_location_ + index_capacity_ * sizeof(Entry);
    h.namelist_allocated_entries = list.size() / 64;
    write_at(0, &h, sizeof h);
    const std::string zeros(index_capacity_ * sizeof(Entry), '\0');
    write_at(index_location_, zeros.data(), zeros.size());
    write_at(h.namelist_location, list.data(), list.size());
    end_ = h.namelist_location + list.size();
}

void GsdFile::reopen(long keep_frames)
{
    Header h{};
    const auto read_at = [&](std::uint64_t offset, void* data, std::size_t size) {
        if (::pread(fd_, data, size, static_cast<off_t>(offset)) != static_cast<ssize_t>(size))
            throw model::Error(path_ + ": cannot be read back to resume (damaged or cut short)");
    };
    read_at(0, &h, sizeof h);
    if (h.magic != gsd_magic || h.gsd_version != gsd_version) throw model::Error(path_ + ": not a GSD file this writer made");
    std::string list(h.namelist_allocated_entries * 64, '\0');
    read_at(h.namelist_location, list.data(), list.size());
    if (list != name_list(names_)) throw model::Error(path_ + ": holds other chunk names than this run writes");
    std::vector<Entry> all(h.index_allocated_entries);
    read_at(h.index_location, all.data(), all.size() * sizeof(Entry));
    // The writer's state after the kept frames, replayed as append() reached it: the data
    // chunks lie where it wrote them, the index where it last moved it.
    index_location_ = header_size;
    index_capacity_ = first_index_capacity;
    end_ = h.namelist_location + list.size();
    for (std::size_t k = 0; k < all.size() && all[k].location != 0 && all[k].frame < static_cast<std::uint64_t>(keep_frames);) {
        const std::uint64_t frame = all[k].frame;
        for (; k < all.size() && all[k].location != 0 && all[k].frame == frame; ++k) {
            entries_.push_back(all[k]);
            end_ = static_cast<std::uint64_t>(all[k].location) + all[k].n * all[k].m * type_size(all[k].type);
        }
        if (entries_.size() >= index_capacity_) {
            while (entries_.size() >= index_capacity_) index_capacity_ *= 2;
            index_location_ = end_;
            end_ += index_capacity_ * sizeof(Entry);
        }
        frames_ = frame + 1;
    }
    std::vector<Entry> index(index_capacity_, Entry{0, 0, 0, 0, 0, 0, 0});
    std::copy(entries_.begin(), entries_.end(), index.begin());
    write_at(index_location_, index.data(), index.size() * sizeof(Entry));
    write_header_index_fields();
    if (::ftruncate(fd_, static_cast<off_t>(end_)) != 0) throw model::Error("cannot cut back " + path_ + ": " + system_reason());
}

std::uint16_t GsdFile::id_of(const std::string& name) const
{
    const auto it = std::find(names_.begin(), names_.end(), name);
    if (it == names_.end()) throw model::Error(path_ + ": chunk " + name + " is not in the file's name list");
    return static_cast<std::uint16_t>(it - names_.begin());
}

void GsdFile::append(const std::vector<GsdChunk>& chunks)
{
    std::vector<const GsdChunk*> order;
    for (const GsdChunk& c : chunks) order.push_back(&c);
    std::sort(order.begin(), order.end(), [&](const GsdChunk* a, const GsdChunk* b) { return id_of(a->name) < id_of(b->name); });
    std::vector<Entry> frame;
    for (const GsdChunk* c : order) {
        if (c->m == 0 || c->bytes.size() != c->n * c->m * type_size(c->type))
            throw model::Error(path_ + ": chunk " + c->name + " has " + std::to_string(c->bytes.size()) + " bytes for its shape");
        write_at(end_, c->bytes.data(), c->bytes.size());
        frame.push_back({frames_, c->n, static_cast<std::int64_t>(end_), c->m, id_of(c->name), c->type, 0});
        end_ += c->bytes.size();
    }
    const std::size_t used = entries_.size();
    entries_.insert(entries_.end(), frame.begin(), frame.end());
    if (entries_.size() < index_capacity_) {   // an entry with location 0 always ends the index
        write_at(index_location_ + used * sizeof(Entry), frame.data(), frame.size() * sizeof(Entry));
    } else {
        // A larger index at the end of the file, complete before the header points to it.
        while (entries_.size() >= index_capacity_) index_capacity_ *= 2;
        std::vector<Entry> index(index_capacity_, Entry{0, 0, 0, 0, 0, 0, 0});
        std::copy(entries_.begin(), entries_.end(), index.begin());
        write_at(end_, index.data(), index.size() * sizeof(Entry));
        index_location_ = end_;
        end_ += index.size() * sizeof(Entry);
        write_header_index_fields();
    }
    ++frames_;
}

void GsdFile::write_header_index_fields()
{
    const std::uint64_t fields[2] = {index_location_, index_capacity_};
    write_at(offsetof(Header, index_location), fields, sizeof fields);
}

}  // namespace io
