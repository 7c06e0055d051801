// The GSD file layer, version 2.0 (the specification's "File layer" page): a 256-byte header,
// an index of 32-byte entries sorted by frame and then by name id, a list of 0-separated
// names in 64-byte segments, and the data chunks. The index and the name list are rewritten
// in place, or moved to the end of the file when they outgrow their blocks.
#include <lubdyn/io/gsd_file.hpp>

#include <algorithm>
#include <bit>
#include <cstring>

namespace lubdyn::io {

namespace {

constexpr std::uint64_t magic = 0x65DF65DF65DF65DFull;
constexpr std::uint32_t file_layer_version = 2u << 16;  // 2.0
constexpr std::size_t header_size = 256, entry_size = 32, segment = 64;

static_assert(std::endian::native == std::endian::little, "GSD files are little-endian; this writer copies memory");

std::size_t type_size(std::uint8_t type) {
    switch (type) {
    case 1: case 5: return 1;
    case 2: case 6: return 2;
    case 3: case 7: case 9: return 4;
    case 4: case 8: case 10: return 8;
    default: return 0;
    }
}

template <class T>
void put(char*& p, T v) {
    std::memcpy(p, &v, sizeof v);
    p += sizeof v;
}

template <class T>
T get(const char*& p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    p += sizeof v;
    return v;
}

}  // namespace

GsdFile::GsdFile(GsdFile&&) noexcept = default;
GsdFile& GsdFile::operator=(GsdFile&&) noexcept = default;
GsdFile::~GsdFile() = default;

void GsdFile::fail(const std::string& what) const { throw GsdError(path_.string() + ": " + what); }

GsdFile GsdFile::create(const std::filesystem::path& path, const std::string& application, const std::string& schema,
                        std::uint32_t schema_version) {
    GsdFile f;
    f.path_ = path;
    if (application.size() >= 64 || schema.size() >= 64) f.fail("application and schema names must be shorter than 64 bytes");
    f.application_ = application;
    f.schema_ = schema;
    f.schema_version_ = schema_version;
    f.file_.open(path, std::ios::in | std::ios::out | std::ios::binary | std::ios::trunc);
    if (!f.file_) f.fail("cannot create the file");
    f.index_capacity_ = 256;
    f.namelist_capacity_ = 16;
    f.index_location_ = header_size;
    f.namelist_location_ = header_size + f.index_capacity_ * entry_size;
    f.write_header();
    f.write_index(0, f.index_capacity_);
    f.write_namelist();
    f.file_.flush();
    if (!f.file_) f.fail("cannot write the file");
    return f;
}

GsdFile GsdFile::open(const std::filesystem::path& path) {
    GsdFile f;
    f.path_ = path;
    f.file_.open(path, std::ios::in | std::ios::out | std::ios::binary);
    if (!f.file_) f.fail("cannot open the file for reading and writing");
    char header[header_size];
    if (!f.file_.read(header, header_size)) f.fail("shorter than a GSD header");
    const char* p = header;
    if (get<std::uint64_t>(p) != magic) f.fail("not a GSD file");
    f.index_location_ = get<std::uint64_t>(p);
    f.index_capacity_ = get<std::uint64_t>(p);
    f.namelist_location_ = get<std::uint64_t>(p);
    f.namelist_capacity_ = get<std::uint64_t>(p);
    f.schema_version_ = get<std::uint32_t>(p);
    const auto version = get<std::uint32_t>(p);
    if (version >> 16 != 2) f.fail("GSD file layer version " + std::to_string(version >> 16) + " (this reader knows 2)");
    f.application_ = std::string(p, strnlen(p, 64));
    f.schema_ = std::string(p + 64, strnlen(p + 64, 64));
    f.file_.seekg(0, std::ios::end);
    const auto size = static_cast<std::uint64_t>(f.file_.tellg());
    if (f.index_location_ + f.index_capacity_ * entry_size > size || f.namelist_location_ + f.namelist_capacity_ * segment > size) {
        f.fail("damaged: the index or name list lies beyond the end of the file");
    }
    std::vector<char> names(f.namelist_capacity_ * segment);
    f.file_.seekg(static_cast<std::streamoff>(f.namelist_location_));
    f.file_.read(names.data(), static_cast<std::streamsize>(names.size()));
    for (std::size_t at = 0; at < names.size() && names[at] != 0;) {
        const std::size_t end = std::find(names.begin() + static_cast<std::ptrdiff_t>(at), names.end(), 0) - names.begin();
        f.name_ids_[std::string(names.data() + at, end - at)] = static_cast<std::uint16_t>(f.names_.size());
        f.names_.emplace_back(names.data() + at, end - at);
        at = end + 1;
    }
    std::vector<char> index(f.index_capacity_ * entry_size);
    f.file_.seekg(static_cast<std::streamoff>(f.index_location_));
    f.file_.read(index.data(), static_cast<std::streamsize>(index.size()));
    if (!f.file_) f.fail("cannot read the index");
    for (const char* q = index.data(); q < index.data() + index.size();) {
        Entry e;
        e.frame = get<std::uint64_t>(q);
        e.n = get<std::uint64_t>(q);
        e.location = get<std::int64_t>(q);
        e.m = get<std::uint32_t>(q);
        e.id = get<std::uint16_t>(q);
        e.type = get<std::uint8_t>(q);
        e.flags = get<std::uint8_t>(q);
        if (e.location == 0) break;
        const bool ordered = f.index_.empty() || e.frame >= f.index_.back().frame;
        if (!ordered || type_size(e.type) == 0 || e.id >= f.names_.size() || e.m == 0 ||
            static_cast<std::uint64_t>(e.location) + e.n * e.m * type_size(e.type) > size) {
            f.fail("damaged index entry " + std::to_string(f.index_.size()));
        }
        f.index_.push_back(e);
    }
    f.frames_ = f.index_.empty() ? 0 : f.index_.back().frame + 1;
    return f;
}

void GsdFile::write_bytes(const std::string& name, GsdType type, std::size_t count, std::uint32_t columns, const char* data,
                          std::size_t size) {
    if (columns == 0 || count % columns != 0) {
        fail("chunk " + name + ": " + std::to_string(count) + " values do not make rows of " + std::to_string(columns));
    }
    if (count == 0) fail("chunk " + name + ": empty (GSD has no empty chunks)");
    auto it = name_ids_.find(name);
    if (it == name_ids_.end()) {
        if (names_.size() == 0xFFFF) fail("more than 65535 chunk names");
        it = name_ids_.emplace(name, static_cast<std::uint16_t>(names_.size())).first;
        names_.push_back(name);
    }
    for (const auto& p : pending_) {
        if (p.entry.id == it->second) fail("chunk " + name + " written twice in frame " + std::to_string(frames_));
    }
    Pending p;
    p.entry = {frames_, count / columns, 0, columns, it->second, static_cast<std::uint8_t>(type), 0};
    p.bytes.assign(data, data + size);
    pending_.push_back(std::move(p));
}

void GsdFile::end_frame() {
    // Data first, then names, then the index: an interrupted frame is never referenced.
    std::sort(pending_.begin(), pending_.end(), [](const Pending& a, const Pending& b) { return a.entry.id < b.entry.id; });
    file_.seekp(0, std::ios::end);
    for (auto& p : pending_) {
        p.entry.location = static_cast<std::int64_t>(file_.tellp());
        file_.write(p.bytes.data(), static_cast<std::streamsize>(p.bytes.size()));
    }
    std::size_t name_bytes = 0;
    for (const auto& n : names_) name_bytes += n.size() + 1;
    if (name_bytes + 1 > namelist_capacity_ * segment) {  // a bigger block at the end
        namelist_capacity_ = 2 * ((name_bytes + 1) / segment + 1);
        file_.seekp(0, std::ios::end);
        namelist_location_ = static_cast<std::uint64_t>(file_.tellp());
        write_namelist();
        write_header();
    } else {
        write_namelist();
    }
    const std::size_t first = index_.size();
    for (const auto& p : pending_) index_.push_back(p.entry);
    pending_.clear();
    // The reader requires every frame number below the index's capacity, too.
    if (index_.size() + 1 > index_capacity_ || frames_ + 1 >= index_capacity_) {
        index_capacity_ = 2 * std::max<std::uint64_t>(index_.size() + 1, frames_ + 2);
        file_.seekp(0, std::ios::end);
        index_location_ = static_cast<std::uint64_t>(file_.tellp());
        write_index(0, index_capacity_);
        write_header();
    } else {
        write_index(first, index_.size());
    }
    ++frames_;
    file_.flush();
    if (!file_) fail("cannot write frame " + std::to_string(frames_ - 1));
}

void GsdFile::truncate_frames(std::uint64_t count) {
    if (count >= frames_) return;
    const auto keep = std::find_if(index_.begin(), index_.end(), [&](const Entry& e) { return e.frame >= count; });
    const std::size_t first = static_cast<std::size_t>(keep - index_.begin()), end = index_.size();
    index_.erase(keep, index_.end());
    frames_ = count;
    write_index(first, end);  // zeros where the dropped entries were
    file_.flush();
    if (!file_) fail("cannot rewrite the index");
}

bool GsdFile::has_chunk(std::uint64_t frame, const std::string& name) const {
    const auto it = name_ids_.find(name);
    if (it == name_ids_.end()) return false;
    return std::any_of(index_.begin(), index_.end(), [&](const Entry& e) { return e.frame == frame && e.id == it->second; });
}

std::pair<GsdFile::Entry, std::vector<char>> GsdFile::read_raw(std::uint64_t frame, const std::string& name) const {
    const auto it = name_ids_.find(name);
    const auto e = it == name_ids_.end() ? index_.end()
                                         : std::find_if(index_.begin(), index_.end(), [&](const Entry& x) {
                                               return x.frame == frame && x.id == it->second;
                                           });
    if (e == index_.end()) fail("no chunk " + name + " in frame " + std::to_string(frame));
    std::vector<char> bytes(e->n * e->m * type_size(e->type));
    file_.seekg(e->location);
    if (!file_.read(bytes.data(), static_cast<std::streamsize>(bytes.size()))) fail("cannot read chunk " + name);
    return {*e, std::move(bytes)};
}

template <class T>
std::vector<T> GsdFile::convert(const Entry& e, const std::vector<char>& bytes) {
    std::vector<T> out(e.n * e.m);
    const char* p = bytes.data();
    for (auto& v : out) {
        switch (e.type) {
        case 1: v = static_cast<T>(get<std::uint8_t>(p)); break;
        case 2: v = static_cast<T>(get<std::uint16_t>(p)); break;
        case 3: v = static_cast<T>(get<std::uint32_t>(p)); break;
        case 4: v = static_cast<T>(get<std::uint64_t>(p)); break;
        case 5: v = static_cast<T>(get<std::int8_t>(p)); break;
        case 6: v = static_cast<T>(get<std::int16_t>(p)); break;
        case 7: v = static_cast<T>(get<std::int32_t>(p)); break;
        case 8: v = static_cast<T>(get<std::int64_t>(p)); break;
        case 9: v = static_cast<T>(get<float>(p)); break;
        default: v = static_cast<T>(get<double>(p)); break;
        }
    }
    return out;
}

template std::vector<double> GsdFile::convert<double>(const Entry&, const std::vector<char>&);
template std::vector<float> GsdFile::convert<float>(const Entry&, const std::vector<char>&);
template std::vector<std::uint64_t> GsdFile::convert<std::uint64_t>(const Entry&, const std::vector<char>&);
template std::vector<std::uint32_t> GsdFile::convert<std::uint32_t>(const Entry&, const std::vector<char>&);
template std::vector<std::int32_t> GsdFile::convert<std::int32_t>(const Entry&, const std::vector<char>&);
template std::vector<std::uint8_t> GsdFile::convert<std::uint8_t>(const Entry&, const std::vector<char>&);

void GsdFile::write_header() {
    char header[header_size] = {};
    char* p = header;
    put(p, magic);
    put(p, index_location_);
    put(p, index_capacity_);
    put(p, namelist_location_);
    put(p, namelist_capacity_);
    put(p, schema_version_);
    put(p, file_layer_version);
    std::memcpy(p, application_.data(), application_.size());
    std::memcpy(p + 64, schema_.data(), schema_.size());
    file_.seekp(0);
    file_.write(header, header_size);
}

void GsdFile::write_namelist() {
    std::vector<char> block(namelist_capacity_ * segment, 0);
    std::size_t at = 0;
    for (const auto& n : names_) {
        std::memcpy(block.data() + at, n.data(), n.size());
        at += n.size() + 1;
    }
    file_.seekp(static_cast<std::streamoff>(namelist_location_));
    file_.write(block.data(), static_cast<std::streamsize>(block.size()));
}

// Writes index entries [first, end) where they belong in the block; entries past the index
// (up to `end`) are written as zeros.
void GsdFile::write_index(std::size_t first, std::size_t end) {
    std::vector<char> block((end - first) * entry_size, 0);
    char* p = block.data();
    for (std::size_t k = first; k < std::min(end, index_.size()); ++k) {
        const Entry& e = index_[k];
        put(p, e.frame);
        put(p, e.n);
        put(p, e.location);
        put(p, e.m);
        put(p, e.id);
        put(p, e.type);
        put(p, e.flags);
    }
    file_.seekp(static_cast<std::streamoff>(index_location_ + first * entry_size));
    file_.write(block.data(), static_cast<std::streamsize>(block.size()));
}

}  // namespace lubdyn::io
