#include "format/metadata.h"

#include <cstring>
#include <string>

#include "common/byte_io.h"
#include "format/container.h"

namespace gtri {

namespace {

// The names a compact item may give as an index (1-based in the file). The
// list is part of the format: append only.
constexpr const char* kWellKnownNames[] = {
    "Software", "Exif:ImageHistory", "DateTime", "Artist", "Copyright", "ImageDescription", "DocumentName",
    "HostComputer", "Make", "Model", "Orientation", "XResolution", "YResolution", "ResolutionUnit",
    "PixelAspectRatio", "ICCProfile", "oiio:ColorSpace", "oiio:Gamma", "oiio:AverageColor", "oiio:ConstantColor",
    "oiio:SHA-1", "Exif:ColorSpace", "Exif:DateTimeOriginal", "Exif:DateTimeDigitized", "Exif:ExposureTime",
    "Exif:FNumber", "Exif:PhotographicSensitivity", "Exif:FocalLength", "Exif:PixelXDimension",
    "Exif:PixelYDimension", "Exif:ExifVersion", "Exif:FlashPixVersion", "Keywords", "IPTC:Caption",
    "worldtocamera", "worldtoscreen", "worldtoNDC", "chromaticities", "screenWindowCenter", "screenWindowWidth",
    "FramesPerSecond", "capDate", "utcOffset", "gtri:data_origin", "gtri:display_window", "XMP", "thumbnail_width",
    "thumbnail_height", "thumbnail_nchannels", "png:compressionLevel", "tiff:Compression", "tiff:PhotometricInterpretation",
    "tiff:PlanarConfiguration", "tiff:RowsPerStrip", "jpeg:subsampling", "CompressionQuality", "openexr:lineOrder",
    "openexr:dwaCompressionLevel", "smpte:TimeCode", "Exif:WhiteBalance", "Exif:Flash", "Exif:LensModel",
    "Exif:ExposureProgram", "Exif:MeteringMode",
};
constexpr size_t kWellKnownCount = sizeof(kWellKnownNames) / sizeof(kWellKnownNames[0]);

// The form byte of a compact item.
constexpr uint8_t kFormType = 0x07;         // bits 0-2: MetaType
constexpr uint8_t kFormHint = 0x08;         // a literal type hint follows
constexpr uint8_t kFormSuffix = 0x10;       // the one string shares its end with an earlier item's
// A shared end this long at least is coded as a reference.
constexpr size_t kMinSharedEnd = 8;
constexpr uint8_t kFormReserved = 0xE0;

// The hint an item's values alone imply: OIIO's name of their type and count.
std::string natural_hint(const MetaItem& m) {
    const char* base = m.type == MetaType::Int32 ? "int" : m.type == MetaType::Float32 ? "float"
                       : m.type == MetaType::String ? "string" : "uint8";
    const size_t n = m.type == MetaType::Int32 ? m.ints.size() : m.type == MetaType::Float32 ? m.floats.size()
                     : m.type == MetaType::String ? m.strings.size() : m.bytes.size();
    return n == 1 ? std::string(base) : std::string(base) + "[" + std::to_string(n) + "]";
}

size_t well_known_index(const std::string& name) {
    for (size_t i = 0; i < kWellKnownCount; ++i)
        if (name == kWellKnownNames[i]) return i + 1;
    return 0;
}

uint32_t zigzag(int32_t v) { return (uint32_t(v) << 1) ^ uint32_t(v >> 31); }
int32_t unzigzag(uint32_t u) { return int32_t((u >> 1) ^ (0u - (u & 1u))); }

// An item's count and values: int32 as 4 bytes (verbose) or a zigzag varint
// (compact); float32 as 4 bytes, strings as `str`, bytes as they are.
void write_values(const MetaItem& m, bool compact, ByteWriter& w) {
    switch (m.type) {
    case MetaType::Int32:
        w.varint(m.ints.size());
        for (int32_t v : m.ints) {
            if (compact) w.varint(zigzag(v));
            else w.u32le(uint32_t(v));
        }
        break;
    case MetaType::Float32:
        w.varint(m.floats.size());
        for (float f : m.floats) {
            uint32_t u;
            std::memcpy(&u, &f, 4);
            w.u32le(u);
        }
        break;
    case MetaType::String:
        w.varint(m.strings.size());
        for (const std::string& str : m.strings) w.str(str);
        break;
    case MetaType::Bytes:
        w.varint(m.bytes.size());
        w.bytes(m.bytes.data(), m.bytes.size());
        break;
    }
}

void write_verbose(const std::vector<MetaItem>& items, ByteWriter& w) {
    w.varint(items.size());
    for (const MetaItem& m : items) {
        w.str(m.name);
        w.str(m.type_hint);
        w.u8(uint8_t(m.type));
        write_values(m, false, w);
    }
}

void write_compact(const std::vector<MetaItem>& items, ByteWriter& w) {
    w.varint(items.size());
    for (size_t i = 0; i < items.size(); ++i) {
        const MetaItem& m = items[i];
        const size_t known = well_known_index(m.name);
        w.varint(known);
        if (!known) w.str(m.name);
        // The earlier one-string item whose string shares the longest end
        // with this one's (the first of equals): this string is then its own
        // start and that string's end.
        size_t ref = items.size(), shared = 0;
        if (m.type == MetaType::String && m.strings.size() == 1) {
            const std::string& s = m.strings[0];
            for (size_t j = 0; j < i; ++j) {
                const MetaItem& e = items[j];
                if (e.type != MetaType::String || e.strings.size() != 1) continue;
                const std::string& t = e.strings[0];
                size_t l = 0;
                while (l < s.size() && l < t.size() && s[s.size() - 1 - l] == t[t.size() - 1 - l]) ++l;
                if (l >= kMinSharedEnd && l > shared) {
                    ref = j;
                    shared = l;
                }
            }
        }
        const bool hint = m.type_hint != natural_hint(m);
        w.u8(uint8_t(m.type) | (hint ? kFormHint : 0) | (ref < items.size() ? kFormSuffix : 0));
        if (hint) w.str(m.type_hint);
        if (ref < items.size()) {
            w.varint(ref);
            w.varint(items[ref].strings[0].size() - shared);
            w.str(m.strings[0].substr(0, m.strings[0].size() - shared));
            continue;
        }
        write_values(m, true, w);
    }
}

// The values of an item of `type`, `count` of them, in either encoding.
bool read_values(ByteReader& r, uint8_t type, uint64_t count, bool compact, MetaItem& m) {
    switch (type) {
    case uint8_t(MetaType::Int32):
        // (Every value takes a byte at least, four in the verbose form.)
        if (count > r.remaining() / (compact ? 1 : 4)) return false;
        for (uint64_t k = 0; k < count && r.ok; ++k) {
            if (compact) {
                const uint64_t u = r.varint();
                if (u > 0xFFFFFFFFull) return false;
                m.ints.push_back(unzigzag(uint32_t(u)));
            } else {
                m.ints.push_back(int32_t(r.u32le()));
            }
        }
        return r.ok;
    case uint8_t(MetaType::Float32):
        if (count > r.remaining() / 4) return false;
        for (uint64_t k = 0; k < count; ++k) {
            const uint32_t u = r.u32le();
            float f;
            std::memcpy(&f, &u, 4);
            m.floats.push_back(f);
        }
        return r.ok;
    case uint8_t(MetaType::String):
        if (count > r.remaining()) return false;
        for (uint64_t k = 0; k < count && r.ok; ++k) m.strings.push_back(r.str(r.remaining()));
        return r.ok;
    case uint8_t(MetaType::Bytes):
        if (count > r.remaining()) return false;
        m.bytes.resize(size_t(count));
        return r.bytes(m.bytes.data(), m.bytes.size());
    default:
        return false;
    }
}

}  // namespace

void write_metadata(const std::vector<MetaItem>& items, int version, std::vector<uint8_t>& out) {
    ByteWriter w(out);
    if (version >= kCompactMetadataVersion) write_compact(items, w);
    else write_verbose(items, w);
}

Status parse_metadata(const uint8_t* data, size_t size, int version, std::vector<MetaItem>& items) {
    const bool compact = version >= kCompactMetadataVersion;
    ByteReader r(data, size);
    const uint64_t n = r.varint();
    // Every item takes at least 3 bytes (4 verbose): a bound before reserving anything.
    if (!r.ok || n > kMaxMetaItems || n * (compact ? 3 : 4) > r.remaining())
        return Status::failure("corrupt metadata chunk (item count)");
    items.clear();
    items.reserve(size_t(n));
    for (uint64_t i = 0; i < n; ++i) {
        MetaItem m;
        uint8_t type = 0;
        if (compact) {
            const uint64_t known = r.varint();
            if (!r.ok || known > kWellKnownCount) return Status::failure("corrupt metadata chunk (name index)");
            m.name = known ? std::string(kWellKnownNames[known - 1]) : r.str(kMaxNameLength);
            const uint8_t form = uint8_t(r.u8());
            type = form & kFormType;
            if (!r.ok || m.name.empty() || (form & kFormReserved) || type < 1 || type > 4)
                return Status::failure("corrupt metadata chunk (item header)");
            const bool hint = form & kFormHint;
            if (hint) m.type_hint = r.str(kMaxNameLength);
            m.type = MetaType(type);
            if (form & kFormSuffix) {
                const uint64_t j = r.varint(), offset = r.varint();
                const std::string start = r.str(r.remaining());
                if (!r.ok || type != uint8_t(MetaType::String) || j >= i || items[size_t(j)].type != MetaType::String ||
                    items[size_t(j)].strings.size() != 1 || offset > items[size_t(j)].strings[0].size())
                    return Status::failure("corrupt metadata chunk (string reference)");
                m.strings.push_back(start + items[size_t(j)].strings[0].substr(size_t(offset)));
            } else {
                const uint64_t count = r.varint();
                if (!r.ok || !read_values(r, type, count, true, m))
                    return Status::failure("corrupt metadata chunk (truncated item)");
            }
            if (!hint) m.type_hint = natural_hint(m);
        } else {
            m.name = r.str(kMaxNameLength);
            m.type_hint = r.str(kMaxNameLength);
            type = uint8_t(r.u8());
            const uint64_t count = r.varint();
            if (!r.ok || m.name.empty()) return Status::failure("corrupt metadata chunk (item header)");
            if (type < 1 || type > 4) return Status::failure("corrupt metadata chunk (unknown type)");
            m.type = MetaType(type);
            if (!read_values(r, type, count, false, m)) return Status::failure("corrupt metadata chunk (truncated item)");
        }
        items.push_back(std::move(m));
    }
    if (r.remaining() != 0) return Status::failure("corrupt metadata chunk (trailing bytes)");
    return Status::success();
}

}  // namespace gtri
