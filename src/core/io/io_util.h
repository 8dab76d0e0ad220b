// Shared helpers for the readers and writers in src/core/io: checked file access, byte
// order, gzip, header text parsing and atomic (temporary file + rename) writes.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "core/volume.h"

namespace vvis::io {

enum class Endian { Little, Big };
Endian host_endian();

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
std::vector<uint8_t> gzip(const uint8_t* data, size_t size, int level = 6);

// Text helpers for header parsing.
std::string trim(const std::string& s);
std::string to_lower(std::string s);
std::vector<std::string> split_ws(const std::string& s);
bool ends_with(const std::string& s, const std::string& suffix);
bool iends_with(const std::string& s, const std::string& suffix);  // case-insensitive
std::string dirname(const std::string& path);    // "" for a bare file name
std::string basename(const std::string& path);
std::string join_path(const std::string& dir, const std::string& file);  // file if absolute
// Strict number parsing of a whole token; false on trailing junk, NaN or overflow.
bool parse_int64(const std::string& s, int64_t* out);
bool parse_double(const std::string& s, double* out);  // finite values only

// Parses exactly n numbers from text into out; throws InputError with the field name and
// the offending text otherwise.
std::vector<int64_t> parse_ints(const std::string& text, size_t n, const std::string& file,
                                const std::string& field);
std::vector<double> parse_doubles(const std::string& text, size_t n, const std::string& file,
                                  const std::string& field);

// Writes a file atomically: `write` gets a FILE* to a temporary file in the same folder;
// on success it is flushed, synced and renamed onto path, on any failure removed. A crash
// never leaves a half-written file under the final name.
void write_file_atomic(const std::string& path, const std::function<void(std::FILE*)>& write);
void write_bytes(std::FILE* f, const void* data, size_t size, const std::string& path);

}  // namespace vvis::io
