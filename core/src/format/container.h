// The .gtri container: header, chunks and CRCs (the metadata chunk's body: metadata.h).
// docs/FORMAT.md is the byte-by-byte description; keep the two in step.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/planes.h"
#include "gtri/codec.h"

namespace gtri {

constexpr uint8_t kMagic[4] = {'G', 'T', 'R', 'I'};
// Version 1: the continuous spline. Version 2 adds sharp edges (a flag per
// interior edge, one value per wedge). Version 3 codes the positions with
// neighbour contexts and a density prior, and says in one bit whether any
// edge is sharp. Version 4 codes flip flags after the first round only for
// edges whose quadrilateral the previous round changed (flip_coder.h).
// Version 5 adds line edges after the coefficients (line_edges.h). Version 6
// adds snapped quantiser levels to the payload prefix (value_snaps.h).
// Version 7 puts the vertices on a lattice of its choosing (position_grid.h,
// 2 bits before the positions). Version 8 codes the metadata chunk compactly
// (metadata.h). Version 9 adds anti-aliased sharp edges and sub-pixel
// vertices (antialias.h). Version 10 range-codes the metadata chunk
// (metadata.h, text_coder.h). Version 11 allows up to 64 channels (the
// format byte's bits 5-7 are the high bits of the count). Version 12 adds
// the texture layer, an 'X' chunk before the payload (texture_coder.h).
// Version 13 lets channels differ in pixel type (a 'C' chunk) and adds the
// palette layer, an 'L' chunk before the payload (palette_coder.h); it is
// what the encoder writes. Version 14 starts the texture layer with the
// byte of its transform and adds the spatial one (texture_coder.h), and
// codes a palette's colours as levels (palette_coder.h); the encoder writes
// it for a file whose texture layer is spatial. Version 15 models a
// palette's labels with wider contexts (palette_coder.h); the encoder writes
// it for every file with a palette up to version 16, which mixes three
// contexts for each of the labels' decisions (palette_coder.h,
// logistic_mixing.h) and is what the encoder writes for a palette now.
// Version 17 adds the PQ transfer (planes.h): the 'T' chunk may name the
// channels it codes after the log transfer's; the encoder writes it for a
// file with such channels. Readers read all seventeen.
constexpr uint8_t kVersion = 17;
constexpr uint8_t kWriteVersion = 13;  // a mesh file's, raised by a layer that needs more
constexpr int kTextureVersion = 12;
constexpr int kChannelTypesVersion = 13;
constexpr int kPaletteVersion = 13;
constexpr uint8_t kMinVersion = 1;

// Hard limits a file must respect, checked before any allocation.
constexpr uint32_t kMaxDimension = 1u << 16;        // width and height
constexpr uint64_t kMaxPixels = uint64_t(1) << 28;  // 16384 x 16384
constexpr int kMaxChannels = 64;
constexpr int kMaxChannelsBefore11 = 4;  // versions 1 to 10
constexpr int kManyChannelsVersion = 11;
constexpr int kPqTransferVersion = 17;
// Samples (pixels x channels) a file may hold: the decoded image's floats.
constexpr uint64_t kMaxSamples = uint64_t(1) << 30;
constexpr size_t kMaxMetaItems = 4096;
constexpr size_t kMaxNameLength = 1024;
// A file holds at least one byte per kPixelsPerFileByte pixels (writers pad
// with a 'p' chunk; real files at 0.002 bpp and above never need to), so a
// small hostile file cannot make the decoder allocate or render a huge image:
// decode memory and time are bounded by a linear function of the file size.
constexpr uint64_t kPixelsPerFileByte = 4096;
// (Counted per group of up to four channels, so that a file of many
// channels does not claim more decode memory per byte.)
inline uint64_t min_file_bytes(uint64_t pixels, int channels) {
    const uint64_t groups = (uint64_t(channels < 1 ? 1 : channels) + 3) / 4;
    return (pixels * groups + kPixelsPerFileByte - 1) / kPixelsPerFileByte;
}

// Header flag bits.
enum HeaderFlags : uint8_t {
    kFlagCustomNames = 1 << 0,  // an 'N' chunk carries the channel names
    kFlagAlpha = 1 << 1,        // the last channel is alpha
    kFlagYCoCg = 1 << 2,        // channels 0..2 are coded as Y, Co, Cg
    kFlagLogTransfer = 1 << 3,  // some channels coded through a transfer: a 'T' chunk says which (version 11; PQ, 17)
    kFlagChannelTypes = 1 << 4, // channels of different pixel types: a 'C' chunk lists them (version 13)
};

struct Header {
    uint32_t width = 0, height = 0;
    uint8_t channels = 0;
    PixelType pixel_type = PixelType::UInt8;
    uint8_t flags = 0;
    uint8_t version = kMinVersion;
    // Bit c: channel c is coded through the log transfer, or the PQ transfer
    // (version 17; planes.h); disjoint. Written as the 'T' chunk,
    // kFlagLogTransfer set exactly when either is not 0.
    uint64_t log_channels = 0;
    uint64_t pq_channels = 0;
    // Empty: every channel is pixel_type. Else one per channel, not all the
    // same, and pixel_type is the widest of them (the largest PixelType):
    // the 'C' chunk, kFlagChannelTypes set exactly when it is not empty.
    std::vector<PixelType> channel_types;
};

// Channel c's pixel type.
inline PixelType channel_type(const Header& h, int c) {
    return h.channel_types.empty() ? h.pixel_type : h.channel_types[size_t(c)];
}
// One type per channel in the header's form: empty when they are all the
// same (that one goes to pixel_type), else the list with pixel_type the widest.
void set_channel_types(Header& h, const std::vector<PixelType>& types);

struct Container {
    Header header;
    std::vector<std::string> channel_names;  // always filled on parse
    std::vector<MetaItem> metadata;
    const uint8_t* payload = nullptr;  // 'P' chunk body, pointing into the file
    size_t payload_size = 0;
    const uint8_t* texture = nullptr;  // 'X' chunk body (version 12), or null
    size_t texture_size = 0;
    const uint8_t* palette = nullptr;  // 'L' chunk body (version 13), or null
    size_t palette_size = 0;
};

std::vector<std::string> standard_channel_names(int channels);

// The coded planes' layout a header describes (size, alpha, YCoCg, the log
// transfer's channels): what the decoder renders and the encoder measures.
PlaneLayout plane_layout_of(const Header& h);

// Appends a whole file: header, optional 'N' and 'M' chunks, the payload.
void write_container(const Header& h, const std::vector<std::string>& names,
                     const std::vector<MetaItem>& metadata,
                     const std::vector<uint8_t>& payload, std::vector<uint8_t>& out);

// A whole file (as write_container wrote it) with an 'X' chunk holding
// `texture` inserted before its payload chunk, its version raised to
// `version` (at least kTextureVersion) if below. `file` must parse.
std::vector<uint8_t> with_texture_chunk(const std::vector<uint8_t>& file, const std::vector<uint8_t>& texture,
                                        int version = kTextureVersion);
// The version a file will have once `with_texture_chunk(file, _, version)` is done.
int version_with_texture(const std::vector<uint8_t>& file, int version);
// The same with an 'L' chunk holding `palette` (version `version`, at least kPaletteVersion).
std::vector<uint8_t> with_palette_chunk(const std::vector<uint8_t>& file, const std::vector<uint8_t>& palette,
                                        int version = kPaletteVersion);

// Parses and checks (magic, version, limits, every CRC). On failure the
// message says what is wrong.
Status parse_container(const uint8_t* data, size_t size, Container& c);

}  // namespace gtri
