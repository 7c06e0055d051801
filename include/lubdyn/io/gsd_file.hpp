/// \file
/// \brief The GSD file layer (version 2.0, written here from its public specification): named,
/// typed N × M chunks grouped in frames, the format of HOOMD-blue's trajectories that OVITO,
/// freud and the `gsd` Python package read (compiled in `lubdyn::io`).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace lubdyn::io {

/// \brief A GSD file that cannot be written or read; the message names the file and why.
class GsdError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// \brief The element type of a chunk, by the specification's numbers.
enum class GsdType : std::uint8_t {
    uint8 = 1, uint16 = 2, uint32 = 3, uint64 = 4, int8 = 5, int16 = 6, int32 = 7, int64 = 8, float32 = 9, float64 = 10
};

namespace detail {
template <class T>
constexpr GsdType gsd_type_of() {
    if constexpr (std::is_same_v<T, std::uint8_t>) return GsdType::uint8;
    else if constexpr (std::is_same_v<T, std::uint16_t>) return GsdType::uint16;
    else if constexpr (std::is_same_v<T, std::uint32_t>) return GsdType::uint32;
    else if constexpr (std::is_same_v<T, std::uint64_t>) return GsdType::uint64;
    else if constexpr (std::is_same_v<T, std::int8_t>) return GsdType::int8;
    else if constexpr (std::is_same_v<T, std::int16_t>) return GsdType::int16;
    else if constexpr (std::is_same_v<T, std::int32_t>) return GsdType::int32;
    else if constexpr (std::is_same_v<T, std::int64_t>) return GsdType::int64;
    else if constexpr (std::is_same_v<T, float>) return GsdType::float32;
    else {
        static_assert(std::is_same_v<T, double>, "GSD chunks hold fixed-width integers, float or double");
        return GsdType::float64;
    }
}
}  // namespace detail

/// \brief Writes a GSD file frame by frame and reads back what it holds.
///
/// Chunks written between two `end_frame` calls form one frame. A frame's data goes to the end
/// of the file and its index entries are added only when the frame ends, so a run killed while
/// writing leaves every complete frame readable. Little-endian hosts only (the format's byte order).
class GsdFile {
public:
    /// \brief Creates `path` anew (replacing a file there) for `schema` at `schema_version`
    /// (major << 16 | minor), written by `application`. \throws GsdError
    static GsdFile create(const std::filesystem::path& path, const std::string& application, const std::string& schema,
                          std::uint32_t schema_version);
    /// \brief Opens an existing file to read it and to append frames to it. \throws GsdError
    /// if it is not a GSD file of version 2 (or 1), or is damaged.
    static GsdFile open(const std::filesystem::path& path);

    GsdFile(GsdFile&&) noexcept;
    GsdFile& operator=(GsdFile&&) noexcept;
    ~GsdFile();

    /// \brief Adds a chunk of `data.size() / columns` rows to the current frame.
    /// \throws GsdError if `columns` does not divide the data or the name was written this frame.
    template <class T>
    void write_chunk(const std::string& name, std::span<const T> data, std::uint32_t columns = 1) {
        write_bytes(name, detail::gsd_type_of<T>(), data.size(), columns,
                    reinterpret_cast<const char*>(data.data()), data.size_bytes());
    }
    template <class T>
    void write_scalar(const std::string& name, T value) {
        write_chunk<T>(name, std::span<const T>(&value, 1));
    }
    /// \brief Commits the current frame. \throws GsdError if the file cannot be written.
    void end_frame();

    /// \brief Number of complete frames.
    std::uint64_t frames() const { return frames_; }
    /// \brief Whether frame `frame` has a chunk of that name.
    bool has_chunk(std::uint64_t frame, const std::string& name) const;
    /// \brief A chunk's values, converted to T from its stored type. \throws GsdError if absent.
    template <class T>
    std::vector<T> read_chunk(std::uint64_t frame, const std::string& name) const {
        const auto raw = read_raw(frame, name);
        return convert<T>(raw.first, raw.second);
    }
    /// \brief Keeps the first `count` frames and forgets the rest, so that frames written next
    /// follow them (a run resumed from an earlier checkpoint). \throws GsdError
    void truncate_frames(std::uint64_t count);

    const std::filesystem::path& path() const { return path_; }

private:
    struct Entry {
        std::uint64_t frame = 0, n = 0;
        std::int64_t location = 0;
        std::uint32_t m = 0;
        std::uint16_t id = 0;
        std::uint8_t type = 0, flags = 0;
    };
    struct Pending {
        Entry entry;
        std::vector<char> bytes;
    };

    GsdFile() = default;
    void write_bytes(const std::string& name, GsdType type, std::size_t count, std::uint32_t columns, const char* data,
                     std::size_t size);
    std::pair<Entry, std::vector<char>> read_raw(std::uint64_t frame, const std::string& name) const;
    template <class T>
    static std::vector<T> convert(const Entry& e, const std::vector<char>& bytes);
    void write_header();
    void write_namelist();
    void write_index(std::size_t first, std::size_t end);
    [[noreturn]] void fail(const std::string& what) const;

    std::filesystem::path path_;
    mutable std::fstream file_;
    std::string application_, schema_;
    std::uint32_t schema_version_ = 0;
    std::uint64_t index_location_ = 0, index_capacity_ = 0;       // entries
    std::uint64_t namelist_location_ = 0, namelist_capacity_ = 0;  // 64-byte segments
    std::vector<Entry> index_;                                    // committed, sorted by (frame, id)
    std::vector<std::string> names_;
    std::map<std::string, std::uint16_t> name_ids_;
    std::vector<Pending> pending_;
    std::uint64_t frames_ = 0;
};

}  // namespace lubdyn::io
