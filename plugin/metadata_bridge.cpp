#include "metadata_bridge.h"

#include <OpenImageIO/strutil.h>

#include <cstring>

namespace gtri_plugin {
using namespace OIIO;

// The oiio: names that describe the image; every other oiio: name steers a
// reader or writer (oiio:threads, oiio:ioproxy, oiio:dither, ...) and is not
// the image's to keep: a file must not depend on how it was written.
static bool oiio_image_fact(string_view name) {
    for (const char* f : {"oiio:ColorSpace", "oiio:Gamma", "oiio:AverageColor", "oiio:ConstantColor", "oiio:SHA-1"})
        if (Strutil::iequals(name, f)) return true;
    return false;
}

static bool skipped(string_view name) {
    return Strutil::iequals(name, "compression") || Strutil::istarts_with(name, "gtri:") ||
           (Strutil::istarts_with(name, "oiio:") && !oiio_image_fact(name)) ||
           // Readers derive these from the ICCProfile bytes, which are kept.
           Strutil::istarts_with(name, "ICCProfile:");
}

// The data window's origin and the display window, which are ImageSpec
// fields rather than attributes, travel as two items of reserved names
// (docs/FORMAT.md, "M"), written only where they differ from the default.
static constexpr const char* kDataOrigin = "gtri:data_origin";
static constexpr const char* kDisplayWindow = "gtri:display_window";

static gtri::MetaItem int_item(const char* name, std::vector<int32_t> values) {
    gtri::MetaItem m;
    m.name = name;
    m.type_hint = values.size() == 2 ? "int[2]" : "int[4]";
    m.type = gtri::MetaType::Int32;
    m.ints = std::move(values);
    return m;
}

static bool provenance(string_view name) {
    return Strutil::iequals(name, "Software") || Strutil::iequals(name, "Exif:ImageHistory") ||
           Strutil::iequals(name, "HostComputer");
}

std::vector<gtri::MetaItem> metadata_from_spec(const ImageSpec& spec, MetadataKept kept) {
    std::vector<gtri::MetaItem> out;
    for (const ParamValue& p : spec.extra_attribs) {
        if (skipped(p.name()) || kept == MetadataKept::None || (kept == MetadataKept::Image && provenance(p.name())))
            continue;
        const TypeDesc t = p.type();
        const size_t n = size_t(p.nvalues()) * t.basevalues();
        gtri::MetaItem m;
        m.name = p.name().string();
        m.type_hint = t.c_str();
        switch (t.basetype) {
        case TypeDesc::INT32:
        case TypeDesc::UINT32:
            m.type = gtri::MetaType::Int32;
            m.ints.resize(n);
            std::memcpy(m.ints.data(), p.data(), n * 4);
            break;
        case TypeDesc::FLOAT:
            m.type = gtri::MetaType::Float32;
            m.floats.resize(n);
            std::memcpy(m.floats.data(), p.data(), n * 4);
            break;
        case TypeDesc::STRING:
            m.type = gtri::MetaType::String;
            for (size_t i = 0; i < n; ++i) m.strings.emplace_back(p.get_ustring(int(i)).string());
            break;
        case TypeDesc::UINT8:
        case TypeDesc::INT8:
            m.type = gtri::MetaType::Bytes;
            m.bytes.resize(n);
            std::memcpy(m.bytes.data(), p.data(), n);
            break;
        default: {
            // Other numeric types (int16, double, ...) travel as their text form.
            m.type = gtri::MetaType::String;
            m.type_hint = "string";
            m.strings.push_back(p.get_string());
            break;
        }
        }
        out.push_back(std::move(m));
    }
    if (spec.x != 0 || spec.y != 0) out.push_back(int_item(kDataOrigin, {spec.x, spec.y}));
    if (spec.full_x != spec.x || spec.full_y != spec.y || spec.full_width != spec.width ||
        spec.full_height != spec.height)
        out.push_back(int_item(kDisplayWindow, {spec.full_x, spec.full_y, spec.full_width, spec.full_height}));
    return out;
}

// Numeric arrays come back with the writer's type (aggregate and array
// length) when the hint agrees with the data, else as plain arrays.
static void restore_numeric(ImageSpec& spec, const std::string& name, const TypeDesc& hint,
                            TypeDesc::BASETYPE base, TypeDesc::BASETYPE alt, const void* data, size_t n) {
    if (n == 0) return;
    const size_t agg = size_t(hint.aggregate);
    if ((hint.basetype == base || hint.basetype == alt) && agg > 0 && n % agg == 0) {
        TypeDesc t = hint;
        t.arraylen = (hint.arraylen == 0 && n == agg) ? 0 : int(n / agg);
        spec.attribute(name, t, data);
    } else {
        spec.attribute(name, n == 1 ? TypeDesc(base) : TypeDesc(base, int(n)), data);
    }
}

void metadata_to_spec(const std::vector<gtri::MetaItem>& items, ImageSpec& spec) {
    for (const gtri::MetaItem& m : items) {
        if (m.type == gtri::MetaType::Int32 && m.ints.size() == 2 && m.name == kDataOrigin) {
            // (The display window, if it differs, comes as an item of its own.)
            spec.x = spec.full_x = m.ints[0];
            spec.y = spec.full_y = m.ints[1];
            continue;
        }
        if (m.type == gtri::MetaType::Int32 && m.ints.size() == 4 && m.ints[2] > 0 && m.ints[3] > 0 &&
            m.name == kDisplayWindow) {
            spec.full_x = m.ints[0];
            spec.full_y = m.ints[1];
            spec.full_width = m.ints[2];
            spec.full_height = m.ints[3];
            continue;
        }
        TypeDesc hint(m.type_hint);
        switch (m.type) {
        case gtri::MetaType::Int32:
            restore_numeric(spec, m.name, hint, TypeDesc::INT32, TypeDesc::UINT32, m.ints.data(), m.ints.size());
            break;
        case gtri::MetaType::Float32:
            restore_numeric(spec, m.name, hint, TypeDesc::FLOAT, TypeDesc::FLOAT, m.floats.data(), m.floats.size());
            break;
        case gtri::MetaType::String:
            if (m.strings.size() == 1) {
                spec.attribute(m.name, m.strings[0]);
            } else if (!m.strings.empty()) {
                std::vector<ustring> us;
                for (const auto& s : m.strings) us.emplace_back(s);
                spec.attribute(m.name, TypeDesc(TypeDesc::STRING, int(us.size())), us.data());
            }
            break;
        case gtri::MetaType::Bytes:
            restore_numeric(spec, m.name, hint, TypeDesc::UINT8, TypeDesc::INT8, m.bytes.data(), m.bytes.size());
            break;
        }
    }
}

}  // namespace gtri_plugin
