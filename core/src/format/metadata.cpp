#include "format/metadata.h"

#include <cstring>
#include <memory>
#include <string>

#include "common/byte_io.h"
#include "format/container.h"
#include "format/range_coder.h"
#include "format/text_coder.h"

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

// The earlier one-string item whose string shares the longest end (at
// least kMinSharedEnd bytes) with item i's one string: {index, shared
// length}, or {i, 0}. The first of equals.
std::pair<size_t, size_t> shared_end_reference(const std::vector<MetaItem>& items, size_t i) {
    const MetaItem& m = items[i];
    size_t ref = i, shared = 0;
    if (m.type != MetaType::String || m.strings.size() != 1) return {ref, shared};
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
    return {ref, shared};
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
        // This string as its own start and an earlier string's end, where they share one.
        const auto [shared_ref, shared] = shared_end_reference(items, i);
        const size_t ref = shared_ref < i ? shared_ref : items.size();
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

// ---- Version 10: the items range-coded (docs/FORMAT.md, "M: metadata", **Version 10**).

// The first byte of a version 10 body: which layout follows.
constexpr uint8_t kLayoutCompact = 0;  // the version 8 compact items
constexpr uint8_t kLayoutCoded = 1;    // the same items, range-coded

// What a coded body may expand to, in units (a byte of a string or of
// bytes, a string, an int, four per float, the item itself): a bound the
// decoder enforces before it allocates, so a small hostile body cannot
// claim gigabytes; writers whose items exceed it use the compact layout.
size_t coded_unit_budget(size_t body_size) { return 256 * body_size + 65536; }

size_t value_units(const MetaItem& m) {
    size_t u = m.ints.size() + 4 * m.floats.size() + m.bytes.size();
    for (const std::string& s : m.strings) u += 1 + s.size();
    return u;
}
// At least what the reader charges for the item (its name and hint as
// strings, whichever way they are coded).
size_t item_units(const MetaItem& m) { return 3 + m.name.size() + m.type_hint.size() + value_units(m); }

struct CodedModels {
    UIntModel count, name, length, ref_back, ref_offset, values;
    BitModel type[3], hint, suffix, same;
    SIntModel ints;
    TextModel text;
};

bool same_values(const MetaItem& a, const MetaItem& b) {
    return a.type == b.type && a.ints == b.ints && a.floats == b.floats && a.strings == b.strings && a.bytes == b.bytes;
}

void encode_text(RangeEncoder& rc, CodedModels& m, const std::string& s) {
    encode_uint(rc, m.length, uint32_t(s.size()));
    for (char c : s) m.text.encode(rc, uint8_t(c));
}

}  // namespace

void write_coded_metadata(const std::vector<MetaItem>& items, std::vector<uint8_t>& out) {
    auto models = std::make_unique<CodedModels>();
    CodedModels& m = *models;
    RangeEncoder rc(out);
    encode_uint(rc, m.count, uint32_t(items.size()));
    for (size_t i = 0; i < items.size(); ++i) {
        const MetaItem& it = items[i];
        const size_t known = well_known_index(it.name);
        encode_uint(rc, m.name, uint32_t(known));
        if (!known) encode_text(rc, m, it.name);
        const int t = int(it.type) - 1;
        rc.encode(m.type[0], t >> 1);
        rc.encode(m.type[1 + (t >> 1)], t & 1);
        const bool hint = it.type_hint != natural_hint(it);
        rc.encode(m.hint, hint);
        if (hint) encode_text(rc, m, it.type_hint);
        if (it.type == MetaType::String) {  // (the reader learns the count later)
            const auto [ref, shared] = shared_end_reference(items, i);
            rc.encode(m.suffix, ref < i);
            if (ref < i) {
                encode_uint(rc, m.ref_back, uint32_t(i - 1 - ref));
                encode_uint(rc, m.ref_offset, uint32_t(items[ref].strings[0].size() - shared));
                encode_text(rc, m, it.strings[0].substr(0, it.strings[0].size() - shared));
                continue;
            }
        }
        if (i > 0) {
            const bool same = same_values(it, items[i - 1]);
            rc.encode(m.same, same);
            if (same) continue;
        }
        switch (it.type) {
        case MetaType::Int32:
            encode_uint(rc, m.values, uint32_t(it.ints.size()));
            for (int32_t v : it.ints) encode_sint(rc, m.ints, v);
            break;
        case MetaType::Float32:
            encode_uint(rc, m.values, uint32_t(it.floats.size()));
            for (float f : it.floats) {
                uint32_t u;
                std::memcpy(&u, &f, 4);
                for (int k = 0; k < 4; ++k) m.text.encode(rc, uint8_t(u >> (8 * k)));
            }
            break;
        case MetaType::String:
            encode_uint(rc, m.values, uint32_t(it.strings.size()));
            for (const std::string& str : it.strings) encode_text(rc, m, str);
            break;
        case MetaType::Bytes:
            encode_uint(rc, m.values, uint32_t(it.bytes.size()));
            for (uint8_t b : it.bytes) m.text.encode(rc, b);
            break;
        }
    }
    rc.finish();
}

namespace {

// The coded layout's reader. `units` counts down what the body may still
// expand to (coded_unit_budget); every length is checked against it first.
class CodedReader {
public:
    CodedReader(const uint8_t* data, size_t size)
        : rc_(data, size), models_(std::make_unique<CodedModels>()), units_(coded_unit_budget(size)) {}

    Status read(std::vector<MetaItem>& items) {
        CodedModels& m = *models_;
        uint32_t n = 0;
        if (!decode_uint(rc_, m.count, n) || n > kMaxMetaItems || rc_.overrun())
            return Status::failure("corrupt metadata chunk (item count)");
        items.clear();
        for (uint32_t i = 0; i < n; ++i) {
            MetaItem it;
            if (!read_item(items, it)) return Status::failure("corrupt metadata chunk (coded item " + std::to_string(i) + ")");
            items.push_back(std::move(it));
        }
        return Status::success();
    }

private:
    bool spend(uint64_t u) {
        if (u > units_) return false;
        units_ -= size_t(u);
        return true;
    }
    bool read_text(std::string& s, size_t max_len) {
        uint32_t len = 0;
        if (!decode_uint(rc_, models_->length, len) || len > max_len || !spend(uint64_t(len) + 1)) return false;
        s.resize(len);
        for (uint32_t k = 0; k < len; ++k) s[k] = char(models_->text.decode(rc_));
        return !rc_.overrun();
    }
    bool read_count(uint32_t& count, uint32_t units_each) {
        return decode_uint(rc_, models_->values, count) && spend(uint64_t(count) * units_each);
    }
    bool read_item(const std::vector<MetaItem>& items, MetaItem& it) {
        CodedModels& m = *models_;
        uint32_t known = 0;
        if (!decode_uint(rc_, m.name, known) || known > kWellKnownCount || !spend(1)) return false;
        if (known) it.name = kWellKnownNames[known - 1];
        else if (!read_text(it.name, kMaxNameLength) || it.name.empty()) return false;
        const int high = rc_.decode(m.type[0]);
        it.type = MetaType(1 + (high << 1 | rc_.decode(m.type[1 + high])));
        const bool hint = rc_.decode(m.hint);
        if (hint && !read_text(it.type_hint, kMaxNameLength)) return false;
        const size_t i = items.size();
        bool done = false;
        if (it.type == MetaType::String && it.strings.empty() && rc_.decode(m.suffix)) {
            // This one string: its own start, then an earlier one-string item's end.
            uint32_t back = 0, offset = 0;
            if (!decode_uint(rc_, m.ref_back, back) || back >= i) return false;
            const MetaItem& e = items[i - 1 - back];
            if (e.type != MetaType::String || e.strings.size() != 1 || !decode_uint(rc_, m.ref_offset, offset) ||
                offset > e.strings[0].size() || !spend(e.strings[0].size() - offset))
                return false;
            std::string start;
            if (!read_text(start, units_)) return false;
            it.strings.push_back(start + e.strings[0].substr(offset));
            done = true;
        }
        if (!done && i > 0 && rc_.decode(m.same)) {
            const MetaItem& e = items[i - 1];
            if (e.type != it.type || !spend(value_units(e))) return false;
            it.ints = e.ints;
            it.floats = e.floats;
            it.strings = e.strings;
            it.bytes = e.bytes;
            done = true;
        }
        if (!done && !read_values(it)) return false;
        if (!hint) it.type_hint = natural_hint(it);
        return !rc_.overrun();
    }
    bool read_values(MetaItem& it) {
        CodedModels& m = *models_;
        uint32_t count = 0;
        switch (it.type) {
        case MetaType::Int32:
            if (!read_count(count, 1)) return false;
            it.ints.resize(count);
            for (int32_t& v : it.ints)
                if (!decode_sint(rc_, m.ints, v)) return false;
            return true;
        case MetaType::Float32:
            if (!read_count(count, 4)) return false;
            it.floats.resize(count);
            for (float& f : it.floats) {
                uint32_t u = 0;
                for (int k = 0; k < 4; ++k) u |= uint32_t(m.text.decode(rc_)) << (8 * k);
                std::memcpy(&f, &u, 4);
            }
            return true;
        case MetaType::String:
            // (Each string spends a unit at least as it is read.)
            if (!decode_uint(rc_, m.values, count) || count > units_) return false;
            for (uint32_t k = 0; k < count; ++k) {
                it.strings.emplace_back();
                if (!read_text(it.strings.back(), units_)) return false;
            }
            return true;
        case MetaType::Bytes:
            if (!read_count(count, 1)) return false;
            it.bytes.resize(count);
            for (uint8_t& b : it.bytes) b = m.text.decode(rc_);
            return true;
        }
        return false;
    }

    RangeDecoder rc_;
    std::unique_ptr<CodedModels> models_;
    size_t units_;
};

}  // namespace

void write_metadata(const std::vector<MetaItem>& items, int version, std::vector<uint8_t>& out) {
    ByteWriter w(out);
    if (version < kCompactMetadataVersion) return write_verbose(items, w);
    if (version < kCodedMetadataVersion) return write_compact(items, w);
    // Version 10: the coded layout where it is smaller and within the
    // reader's expansion bound, else the compact one.
    std::vector<uint8_t> compact, coded;
    ByteWriter cw(compact);
    write_compact(items, cw);
    write_coded_metadata(items, coded);
    size_t units = 0;
    for (const MetaItem& m : items) units += item_units(m);
    const bool use_coded = coded.size() < compact.size() && units <= coded_unit_budget(coded.size());
    w.u8(use_coded ? kLayoutCoded : kLayoutCompact);
    w.bytes(use_coded ? coded.data() : compact.data(), use_coded ? coded.size() : compact.size());
}

Status parse_metadata(const uint8_t* data, size_t size, int version, std::vector<MetaItem>& items) {
    if (version >= kCodedMetadataVersion) {
        if (size < 1 || data[0] > kLayoutCoded) return Status::failure("corrupt metadata chunk (layout)");
        if (data[0] == kLayoutCoded) return CodedReader(data + 1, size - 1).read(items);
        ++data;
        --size;
    }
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
