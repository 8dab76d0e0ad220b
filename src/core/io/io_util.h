// Shared helpers for the readers and writers in src/core/io: checked file access, byte
// order, gzip, header text parsing (io_util.cpp); data files named by headers and atomic
// (temporary file + rename) writes, file identity and the overwrite checks (io_files.cpp).
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/volume.h"

namespace vvis::io {

enum class Endian { Little, Big };
Endian host_endian();
// Reads "little" or "big" (already lower case); false for anything else.
bool parse_endian(const std::string& lower, Endian* out);

// Throws InputError(file, field) when `bytes` (what a header makes the reader allocate: the
// voxels, plus the decompressed stream for compressed data) exceed available_memory_bytes().
// Readers call it after checking the file holds the data and before allocating.
void check_memory(uint64_t bytes, const std::string& file, const std::string& field);

// Size of a regular file; throws InputError (field "path") when it does not exist, is a
// directory or cannot be opened.
uint64_t file_size(const std::string& path);

// Reads at most max_bytes of a file (whole file when it is smaller).
std::vector<uint8_t> read_file_prefix(const std::string& path, uint64_t max_bytes);
std::vector<uint8_t> read_file(const std::string& path, uint64_t max_bytes = UINT64_MAX);

// Reads vol.byte_count() bytes starting at offset into vol's voxels, after checking that
// the file holds them (error names `field`), then converts from `endian` to host order.
void read_voxels(const std::string& path, uint64_t offset, Endian endian, Volume& vol,
                 const std::string& field);

// Copies bytes into vol's voxels (size must match) converting byte order.
void fill_voxels(const uint8_t* data, size_t size, Endian endian, Volume& vol,
                 const std::string& file, const std::string& field);

// Swaps each element of `count` elements of `width` bytes in place.
void swap_bytes(uint8_t* data, size_t count, size_t width);

// vol's voxels in little-endian order, as the writers store them: vol's own bytes on a
// little-endian host or for 1-byte voxels, else a byte-swapped copy kept in scratch.
const uint8_t* little_endian_voxels(const Volume& vol, std::vector<uint8_t>& scratch);

// "W x H x D type", a volume's size in error messages.
std::string dims_text(const Dims& dims, VoxelType type);

// Decompresses a gzip (or zlib) stream. expected is the exact decompressed size the header
// promises; more or less data, or a corrupt stream, is an InputError naming file and field.
// Decompression stops as soon as expected bytes are exceeded, so a lying stream cannot
// allocate more than the header (already checked against kMaxVoxelCount) allows.
std::vector<uint8_t> gunzip(const uint8_t* data, size_t size, size_t expected,
                            const std::string& file, const std::string& field);
// Decompresses a whole gzip file of unknown size, refusing more than max_bytes.
std::vector<uint8_t> gunzip_unbounded(const uint8_t* data, size_t size, size_t max_bytes,
                                      const std::string& file);
bool is_gzip(const uint8_t* data, size_t size);
// Deflate never compresses better than about 1032:1, so `compressed` bytes of gzip or zlib
// data cannot hold more than about 1032 times as much; a header promising `expected` bytes
// beyond that is refused before anything is allocated.
constexpr uint64_t kMaxDeflateRatio = 1032;
inline bool can_inflate_to(uint64_t compressed, uint64_t expected) {
    return expected / kMaxDeflateRatio <= compressed + 64;
}
std::vector<uint8_t> gzip(const uint8_t* data, size_t size, int level = 6);

// Text helpers for header parsing.
std::string trim(const std::string& s);
std::string to_lower(std::string s);
std::vector<std::string> split_ws(const std::string& s);
bool ends_with(const std::string& s, const std::string& suffix);
bool iends_with(const std::string& s, const std::string& suffix);  // case-insensitive
bool iequals(const std::string& a, const std::string& b);          // case-insensitive
std::string dirname(const std::string& path);                      // "" for a bare file name
std::string basename(const std::string& path);
std::string join_path(const std::string& dir, const std::string& file);  // file if absolute
// Strict number parsing of a whole token; false on trailing junk, NaN or overflow.
bool parse_int64(const std::string& s, int64_t* out);
bool parse_double(const std::string& s, double* out);  // finite values only

// The shortest decimal text ("%.*g" with 6 to 17 digits) that reads back as exactly v, for
// header numbers (spacings, extents) that must survive a write and a read bit for bit.
std::string format_exact(double v);
std::string format_exact(float v);  // shortest text that reads back as the same float

// Parses exactly n numbers from text into out; throws InputError with the field name and
// the offending text otherwise.
std::vector<int64_t> parse_ints(const std::string& text, size_t n, const std::string& file,
                                const std::string& field);
std::vector<double> parse_doubles(const std::string& text, size_t n, const std::string& file,
                                  const std::string& field);

// A voxel type's name in one format's header; each format keeps a table of these.
struct TypeName {
    VoxelType type;
    const char* name;
};
// The name of type in table; the tables list every VoxelType.
template <size_t N>
const char* type_name(const TypeName (&table)[N], VoxelType type) {
    for (const TypeName& t : table)
        if (t.type == type) return t.name;
    return table[N - 1].name;
}
// The type whose name in table equals name, ignoring case; false when none does.
template <size_t N>
bool find_type_name(const TypeName (&table)[N], const std::string& name, VoxelType* type) {
    for (const TypeName& t : table) {
        if (iequals(name, t.name)) {
            *type = t.type;
            return true;
        }
    }
    return false;
}

// Reads a text header line by line from the start of path, for formats whose data may
// follow the header in the same file. on_line gets each line (without its '\n') and the
// offset of the byte after it, and returns true where the header ends. So that a large data
// part is not read for its header, the prefix read grows (64 KiB, then four times more up to
// max_bytes); each time, restart() is called and the lines are given again from the first.
// A last line without '\n' is given only at the end of the file.
enum class HeaderScan { Ended, EndOfFile, TooLong };
HeaderScan scan_header_lines(
    const std::string& path, uint64_t max_bytes, const std::function<void()>& restart,
    const std::function<bool(const std::string& line, uint64_t next)>& on_line);

// A warning note when a data file holds more bytes after the voxels than the header
// accounts for (bytes - end of the voxels): often a header whose dimensions or type are
// wrong. Appended to notes; nothing when there are none.
void note_trailing_bytes(std::vector<VolumeNote>* notes, const std::string& data_path,
                         uint64_t data_size, uint64_t voxels_end);

// Whether a data-file field's tokens are a file pattern: "FORMAT MIN MAX STEP [SUBDIM]"
// with a printf conversion in FORMAT and integers after it (NRRD's "data file", MetaImage's
// ElementDataFile). A lone name with a '%' in it is a file name ("pc%d.raw").
bool is_file_pattern(const std::vector<std::string>& tokens);

// The data file `name` that a header at header_path names in `field`, relative to the
// header's folder; an InputError naming the header and the field when it cannot be read.
std::string resolve_data_file(const std::string& header_path, const std::string& name,
                              const std::string& field);

// A writer of a detached header (OUT.mhd with OUT.raw) calls this before writing: an
// existing data_path is replaced only when the existing header_path names it in one of its
// `keys` fields (lower case, e.g. "elementdatafile"), i.e. when an earlier output of the
// same name is replaced, header and data together. Otherwise it is a file the user made (a
// headerless scan, another header's data) and this is an InputError naming it and field.
void check_data_file_free(const std::string& header_path, const std::string& data_path,
                          const std::string& field, const std::vector<std::string>& keys);

// Writes a file atomically: `write` gets a FILE* to a temporary file in the same folder;
// on success it is flushed, synced and renamed onto path, on any failure removed. A crash
// never leaves a half-written file under the final name. A kill mid-save leaves the
// temporary (PATH.tmp-PID-N, never the final name); the next successful save of the same
// path removes those whose process is gone. An existing path that is write-protected (for
// this user) is an InputError, not replaced. A path that is a symbolic link is written where
// the link points (the link stays).
void write_file_atomic(const std::string& path, const std::function<void(std::FILE*)>& write);

// A file's identity: its device and inode where it exists (so links and other names of it
// compare equal), else its absolute path with ".", ".." and links in the folders resolved.
struct FileKey {
    bool exists = false;
    uint64_t device = 0, inode = 0;
    std::string path;
    bool operator<(const FileKey& o) const {
        if (exists != o.exists) return exists < o.exists;
        if (exists) return device != o.device ? device < o.device : inode < o.inode;
        return path < o.path;
    }
    bool operator==(const FileKey& o) const { return !(*this < o) && !(o < *this); }
};
FileKey file_key(const std::string& path);
// An InputError (output, field) when output is one of inputs (the same text or FileKey):
// writing it would replace a file the data came from (a header's detached data file, a
// slice of a series, a TF). overwrite_error is that error, for callers that match files
// themselves (app::check_outputs).
void check_not_an_input(const std::string& output, const std::string& field,
                        const std::vector<std::string>& inputs);
InputError overwrite_error(const std::string& output, const std::string& field,
                           const std::string& input);
// Files that belong together (a header and its data file): every temporary is written and
// synced first, then they are renamed in order, so a crash can pair a new file with an old
// one only between two renames (microseconds), not while a large file is being written.
struct AtomicFile {
    std::string path;
    std::function<void(std::FILE*)> write;
};
void write_files_atomic(const std::vector<AtomicFile>& files);
void write_bytes(std::FILE* f, const void* data, size_t size, const std::string& path);

}  // namespace vvis::io
