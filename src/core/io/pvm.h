// Roettger's DDS codec ("differential data stream"), which compresses PVM volumes (pvm.cpp).
// read_pvm / write_pvm, the format's entry points, are in formats.h; the codec is declared
// here so that tests can feed it hand-made streams.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace vvis::io {

// The DDS magics: "DDS v3d\n" (version 1) and "DDS v3e\n" (version 2, for streams of more
// than 2^24 bytes, byte planes interleaved in blocks).
bool is_dds(const uint8_t* data, size_t size);

// Decodes a whole DDS file (magic included). A stream that ends inside a run, or decodes to
// more than max_bytes, is an InputError naming file and field "DDS stream"; so the output
// never grows beyond what the stream itself holds (at most ~102 bytes per compressed byte).
std::vector<uint8_t> dds_decode(const uint8_t* data, size_t size, uint64_t max_bytes,
                                const std::string& file);

// Encodes bytes as a DDS file (magic included) that dds_decode, and Roettger's readDDSfile,
// read back: skip is the interleave step (bytes per voxel, 1..4), strip the prediction
// distance in bytes (a row: the volume's width, 1..65536).
std::vector<uint8_t> dds_encode(const uint8_t* data, size_t size, unsigned skip, unsigned strip);

// DDS byte-plane (de)interleaving, in chunks of skip*block bytes (block 0: the whole array).
// deinterleave gathers byte 0 of every skip-byte group, then byte 1, ...; interleave undoes it.
void dds_deinterleave(uint8_t* data, size_t size, unsigned skip, uint64_t block);
void dds_interleave(uint8_t* data, size_t size, unsigned skip, uint64_t block);

}  // namespace vvis::io
