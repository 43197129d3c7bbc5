#include "format/container.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "common/byte_io.h"
#include "common/crc32.h"
#include "format/metadata.h"

namespace gtri {

// Fuzzing builds accept bad CRCs so that the fuzzer reaches the payload
// decoder instead of stopping at the checksum (libFuzzer's convention).
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
static constexpr bool kSkipCrcForFuzzing = true;
#else
static constexpr bool kSkipCrcForFuzzing = false;
#endif

PlaneLayout plane_layout_of(const Header& h) {
    PlaneLayout L = plan_layout(int(h.width), int(h.height), h.channels, (h.flags & kFlagAlpha) ? h.channels - 1 : -1);
    L.ycocg = (h.flags & kFlagYCoCg) != 0;
    L.log_channels = h.log_channels;
    L.pq_channels = h.pq_channels;
    return L;
}

void set_channel_types(Header& h, const std::vector<PixelType>& types) {
    h.channel_types.clear();
    if (types.empty()) return;
    h.pixel_type = *std::max_element(types.begin(), types.end());
    if (std::any_of(types.begin(), types.end(), [&](PixelType t) { return t != types[0]; })) h.channel_types = types;
}

std::vector<std::string> standard_channel_names(int channels) {
    switch (channels) {
    case 1: return {"Y"};
    case 2: return {"Y", "A"};
    case 3: return {"R", "G", "B"};
    case 4: return {"R", "G", "B", "A"};
    default: break;
    }
    // (OIIO's default names past four.)
    std::vector<std::string> names = {"R", "G", "B", "A"};
    for (int c = 4; c < channels; ++c) names.push_back("channel" + std::to_string(c));
    return names;
}

static void write_chunk(std::vector<uint8_t>& out, uint8_t tag, const std::vector<uint8_t>& body) {
    ByteWriter w(out);
    w.u8(tag);
    w.varint(body.size());
    w.bytes(body.data(), body.size());
    uint32_t crc = crc32(&tag, 1);
    crc = crc32(body.data(), body.size(), crc);
    w.u32le(crc);
}

void write_container(const Header& h, const std::vector<std::string>& names,
                     const std::vector<MetaItem>& metadata,
                     const std::vector<uint8_t>& payload, std::vector<uint8_t>& out) {
    ByteWriter w(out);
    size_t start = out.size();
    w.bytes(kMagic, 4);
    // (A file naming PQ channels is of version 17 at least, whatever the caller's.)
    w.u8(h.pq_channels ? std::max(h.version, uint8_t(kPqTransferVersion)) : h.version);
    w.varint(h.width);
    w.varint(h.height);
    // Channel count - 1: its low 3 bits in bits 0-2, the high 3 in bits 5-7 (version 11).
    w.u8(uint8_t(((h.channels - 1) & 7) | (uint8_t(h.pixel_type) << 3) | (((h.channels - 1) >> 3) << 5)));
    const bool transfer = h.log_channels || h.pq_channels;
    uint8_t flags = uint8_t(transfer ? h.flags | kFlagLogTransfer : h.flags & ~kFlagLogTransfer);
    flags = uint8_t(h.channel_types.empty() ? flags & ~kFlagChannelTypes : flags | kFlagChannelTypes);
    w.u8(flags);
    w.u32le(crc32(out.data() + start, out.size() - start));
    if (h.flags & kFlagCustomNames) {
        std::vector<uint8_t> body;
        ByteWriter bw(body);
        for (const std::string& s : names) bw.str(s);
        write_chunk(out, 'N', body);
    }
    if (transfer) {
        std::vector<uint8_t> body;
        ByteWriter bw(body);
        bw.varint(h.log_channels);
        if (h.pq_channels) bw.varint(h.pq_channels);  // (a reader refuses it below version 17)
        write_chunk(out, 'T', body);
    }
    if (!h.channel_types.empty()) {
        std::vector<uint8_t> body;
        for (PixelType t : h.channel_types) body.push_back(uint8_t(t));
        write_chunk(out, 'C', body);
    }
    if (!metadata.empty()) {
        std::vector<uint8_t> body;
        write_metadata(metadata, h.version, body);
        write_chunk(out, 'M', body);
    }
    const size_t payload_chunk = 1 + varint_size(payload.size()) + payload.size() + 4;
    const uint64_t need = min_file_bytes(uint64_t(h.width) * h.height, h.channels);
    const size_t have = out.size() - start + payload_chunk;
    if (have < need) {
        // Padding: an ancillary chunk of zeros (tag, length, body, CRC >= 6 bytes).
        const size_t deficit = size_t(need - have);
        write_chunk(out, 'p', std::vector<uint8_t>(deficit > 6 ? deficit - 6 : 0, 0));
    }
    write_chunk(out, 'P', payload);
}

// A whole file with a chunk inserted before its payload chunk, its version
// raised to `version` if below.
static std::vector<uint8_t> with_chunk_before_payload(const std::vector<uint8_t>& file, uint8_t tag,
                                                      const std::vector<uint8_t>& chunk_body, uint8_t version) {
    Container c;
    if (!parse_container(file.data(), file.size(), c)) throw std::invalid_argument("with_chunk_before_payload: not a gtri file");
    // The payload chunk: its tag, its length's varint, its body.
    const size_t body = size_t(c.payload - file.data());
    const size_t chunk = body - 1 - varint_size(c.payload_size);
    std::vector<uint8_t> out(file.begin(), file.begin() + ptrdiff_t(chunk));
    if (out[4] < version) {
        // The version byte is under the header's CRC: both rewritten.
        ByteReader r(out.data(), out.size());
        r.pos = 5;
        r.varint();
        r.varint();
        const size_t header_end = r.pos + 2;
        out[4] = version;
        const uint32_t crc = crc32(out.data(), header_end);
        for (int i = 0; i < 4; ++i) out[header_end + size_t(i)] = uint8_t(crc >> (8 * i));
    }
    write_chunk(out, tag, chunk_body);
    out.insert(out.end(), file.begin() + ptrdiff_t(chunk), file.end());
    return out;
}

std::vector<uint8_t> with_texture_chunk(const std::vector<uint8_t>& file, const std::vector<uint8_t>& texture,
                                        int version) {
    return with_chunk_before_payload(file, 'X', texture, uint8_t(std::max(version, kTextureVersion)));
}

int version_with_texture(const std::vector<uint8_t>& file, int version) {
    if (file.size() < 5) throw std::invalid_argument("version_with_texture: not a gtri file");
    return std::max({int(file[4]), version, kTextureVersion});
}

std::vector<uint8_t> with_palette_chunk(const std::vector<uint8_t>& file, const std::vector<uint8_t>& palette,
                                        int version) {
    return with_chunk_before_payload(file, 'L', palette, uint8_t(std::max(version, kPaletteVersion)));
}

// A chunk tag for an error message: the letter in quotes when it is a
// printable ASCII character, else its hex value, so that a damaged file
// never puts bytes into a message that are not valid UTF-8.
static std::string tag_text(uint8_t tag) {
    if (tag >= 0x21 && tag <= 0x7E) return "'" + std::string(1, char(tag)) + "'";
    static const char* hex = "0123456789ABCDEF";
    return std::string("0x") + hex[tag >> 4] + hex[tag & 15];
}

Status parse_container(const uint8_t* data, size_t size, Container& c) {
    if (size < 4 || std::memcmp(data, kMagic, 4) != 0)
        return Status::failure("not a gtri file (bad magic number)");
    ByteReader r(data, size);
    r.pos = 4;
    Header& h = c.header;
    h.version = uint8_t(r.u8());
    if (r.ok && (h.version < kMinVersion || h.version > kVersion))
        return Status::failure("unsupported gtri version " + std::to_string(h.version) + " (this reader knows versions " +
                               std::to_string(kMinVersion) + " to " + std::to_string(kVersion) + ")");
    uint64_t w = r.varint(), hh = r.varint();
    uint8_t fmt = uint8_t(r.u8());
    h.flags = uint8_t(r.u8());
    size_t header_end = r.pos;
    uint32_t stored_crc = r.u32le();
    if (!r.ok) return Status::failure("truncated gtri file (header)");
    if (crc32(data, header_end) != stored_crc && !kSkipCrcForFuzzing)
        return Status::failure("corrupt gtri file: header CRC mismatch");
    if (w == 0 || hh == 0) return Status::failure("corrupt gtri file: zero image size");
    if (w > kMaxDimension || hh > kMaxDimension || w * hh > kMaxPixels)
        return Status::failure("gtri file exceeds the size limits (" + std::to_string(w) + "x" +
                               std::to_string(hh) + ")");
    const int channels = 1 + ((fmt & 7) | (fmt >> 5) << 3);
    if (channels > (h.version >= kManyChannelsVersion ? kMaxChannels : kMaxChannelsBefore11))
        return Status::failure("corrupt gtri file: bad format byte (" + std::to_string(channels) + " channels)");
    if (w * hh * uint64_t(channels) > kMaxSamples)
        return Status::failure("gtri file exceeds the size limits (" + std::to_string(w) + "x" + std::to_string(hh) +
                               " x " + std::to_string(channels) + " channels, more than 2^30 samples)");
    if (size < min_file_bytes(w * hh, channels))
        return Status::failure("corrupt gtri file: " + std::to_string(size) + " bytes cannot hold a " +
                               std::to_string(w) + "x" + std::to_string(hh) + " image (at least " +
                               std::to_string(min_file_bytes(w * hh, channels)) + ")");
    h.width = uint32_t(w);
    h.height = uint32_t(hh);
    h.channels = uint8_t(channels);
    uint8_t ptype = uint8_t((fmt >> 3) & 3);
    if ((h.flags & 0xE0) || ((h.flags & kFlagLogTransfer) && h.version < kManyChannelsVersion) ||
        ((h.flags & kFlagChannelTypes) && h.version < kChannelTypesVersion))
        return Status::failure("corrupt gtri file: unknown header flags");
    h.pixel_type = PixelType(ptype);

    c.channel_names = standard_channel_names(h.channels);
    c.metadata.clear();
    c.payload = nullptr;
    c.texture = nullptr;
    c.texture_size = 0;
    c.palette = nullptr;
    c.palette_size = 0;
    bool have_names = false, have_meta = false, have_transfer = false;
    h.log_channels = 0;
    h.pq_channels = 0;
    h.channel_types.clear();
    while (r.remaining() > 0) {
        uint8_t tag = uint8_t(r.u8());
        uint64_t len = r.varint();
        if (!r.ok || len > r.remaining() || r.remaining() - len < 4)
            return Status::failure("truncated gtri file (chunk " + tag_text(tag) + ")");
        const uint8_t* body = data + r.pos;
        r.pos += size_t(len);
        uint32_t crc = r.u32le();
        uint32_t actual = crc32(&tag, 1);
        actual = crc32(body, size_t(len), actual);
        if (crc != actual && !kSkipCrcForFuzzing)
            return Status::failure("corrupt gtri file: CRC mismatch in chunk " + tag_text(tag));
        if (tag == 'N') {
            if (have_names || !(h.flags & kFlagCustomNames)) return Status::failure("corrupt gtri file: unexpected names chunk");
            ByteReader nr(body, size_t(len));
            c.channel_names.clear();
            for (int i = 0; i < h.channels; ++i) c.channel_names.push_back(nr.str(kMaxNameLength));
            if (!nr.ok || nr.remaining()) return Status::failure("corrupt gtri file: bad names chunk");
            have_names = true;
        } else if (tag == 'T') {
            // Which channels the log transfer codes and (version 17, when
            // the chunk goes on) the PQ transfer: masks of existing
            // channels, disjoint, not both empty.
            ByteReader tr(body, size_t(len));
            h.log_channels = tr.varint();
            if (h.version >= kPqTransferVersion && tr.ok && tr.remaining()) {
                h.pq_channels = tr.varint();
                if (h.pq_channels == 0) tr.ok = false;  // (written only when not empty)
            }
            const uint64_t all = h.channels >= 64 ? ~uint64_t(0) : (uint64_t(1) << h.channels) - 1;
            const uint64_t any = h.log_channels | h.pq_channels;
            if (have_transfer || !(h.flags & kFlagLogTransfer) || !tr.ok || tr.remaining() || any == 0 ||
                (any & ~all) || (h.log_channels & h.pq_channels))
                return Status::failure("corrupt gtri file: bad transfer chunk");
            have_transfer = true;
        } else if (tag == 'C') {
            // One type per channel, in the header's form: mixed, the header's the widest.
            bool ok = !(h.channel_types.size() || !(h.flags & kFlagChannelTypes) || len != h.channels);
            for (size_t i = 0; ok && i < size_t(len); ++i) ok = body[i] <= uint8_t(PixelType::Float);
            if (ok) {
                std::vector<PixelType> types;
                for (size_t i = 0; i < size_t(len); ++i) types.push_back(PixelType(body[i]));
                Header check = h;
                set_channel_types(check, types);
                ok = check.pixel_type == h.pixel_type && !check.channel_types.empty();
                if (ok) h.channel_types = std::move(types);
            }
            if (!ok) return Status::failure("corrupt gtri file: bad channel types chunk");
        } else if (tag == 'M') {
            if (have_meta) return Status::failure("corrupt gtri file: two metadata chunks");
            Status s = parse_metadata(body, size_t(len), h.version, c.metadata);
            if (!s) return s;
            have_meta = true;
        } else if (tag == 'X') {
            if (h.version < kTextureVersion || c.texture || len == 0)
                return Status::failure("corrupt gtri file: unexpected texture chunk");
            c.texture = body;
            c.texture_size = size_t(len);
        } else if (tag == 'L') {
            if (h.version < kPaletteVersion || c.palette || len == 0)
                return Status::failure("corrupt gtri file: unexpected palette chunk");
            c.palette = body;
            c.palette_size = size_t(len);
        } else if (tag == 'P') {
            c.payload = body;
            c.payload_size = size_t(len);
            if (r.remaining() != 0) return Status::failure("corrupt gtri file: bytes after the payload chunk");
        } else if (tag >= 'a' && tag <= 'z') {
            continue;  // ancillary chunk of a later writer: safe to skip
        } else {
            return Status::failure("corrupt gtri file: unknown critical chunk " + tag_text(tag));
        }
    }
    if (!c.payload) return Status::failure("truncated gtri file (no payload chunk)");
    if ((h.flags & kFlagCustomNames) && !have_names) return Status::failure("corrupt gtri file: names chunk missing");
    if ((h.flags & kFlagLogTransfer) && !have_transfer)
        return Status::failure("corrupt gtri file: transfer chunk missing");
    if (c.palette && c.texture) return Status::failure("corrupt gtri file: a palette and a texture layer together");
    if ((h.flags & kFlagChannelTypes) && h.channel_types.empty())
        return Status::failure("corrupt gtri file: channel types chunk missing");
    return Status::success();
}

}  // namespace gtri
