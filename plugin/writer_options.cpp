#include "writer_options.h"

#include <OpenImageIO/strutil.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace gtri_plugin {
using namespace OIIO;

namespace {

// The attributes a gtri reader puts on the spec it reports: oiiotool carries
// them into the writer of a re-encode, where they mean nothing.
bool is_reader_attribute(string_view name) {
    for (const char* r : {"gtri:vertex_count", "gtri:triangle_count", "gtri:flip_count", "gtri:file_bpp",
                          "gtri:version", "gtri:wireframe"})
        if (Strutil::iequals(name, r)) return true;
    return false;
}

bool is_option(string_view name) {
    for (const char* o : {"gtri:bpp", "gtri:vertices", "gtri:anisotropy", "gtri:mesh", "gtri:edges", "gtri:lines",
                          "gtri:snaps", "gtri:lattice", "gtri:effort", "gtri:metadata"})
        if (Strutil::iequals(name, o)) return true;
    return false;
}

// A number written in full: "0.25", " 3 ", "1e3"; not "", "abc", "2x", "nan".
bool parse_number(const std::string& text, double& value) {
    const char* s = text.c_str();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s, &end);
    if (end == s || errno == ERANGE) return false;
    while (*end == ' ' || *end == '\t') ++end;
    if (*end != '\0' || !std::isfinite(v)) return false;
    value = v;
    return true;
}

// The attribute as a number, whatever type oiiotool or an application gave
// it (--attrib makes ints, floats or strings from the text). False if it is
// none of these or does not read as a finite number.
bool number_of(const ParamValue& p, double& value) {
    const TypeDesc t = p.type();
    if (t.aggregate != TypeDesc::SCALAR || t.arraylen != 0) return false;
    switch (t.basetype) {
    case TypeDesc::STRING: return parse_number(p.get_string(), value);
    case TypeDesc::INT32:
    case TypeDesc::UINT32:
    case TypeDesc::INT16:
    case TypeDesc::UINT16:
    case TypeDesc::INT8:
    case TypeDesc::UINT8:
    case TypeDesc::INT64: value = double(p.get_int()); return true;
    case TypeDesc::FLOAT:
    case TypeDesc::DOUBLE:
    case TypeDesc::HALF: value = double(p.get_float()); return std::isfinite(value);
    default: return false;
    }
}

// The attribute's text: a string as it is, a number in its usual form.
std::string text_of(const ParamValue& p) { return Strutil::strip(p.get_string()); }

struct Reader {
    const ImageSpec& spec;
    std::string& error;

    const ParamValue* find(const char* name) const { return spec.find_attribute(name); }

    bool fail(std::string message) {
        error = "gtri: " + std::move(message);
        return false;
    }

    // A number in [lo, hi] (integer if `integral`); absent: `value` stays.
    bool number(const char* name, double lo, double hi, bool integral, double& value, const char* range) {
        const ParamValue* p = find(name);
        if (!p) return true;
        double v = 0;
        if (!number_of(*p, v) || v < lo || v > hi || (integral && v != std::floor(v)))
            return fail(Strutil::fmt::format("{} must be {}, not \"{}\"", name, range, text_of(*p)));
        value = v;
        return true;
    }

    // One of `choices` (any case; numbers as their text); absent: `value` stays.
    bool choice(const char* name, std::initializer_list<const char*> choices, std::string& value, const char* what) {
        const ParamValue* p = find(name);
        if (!p) return true;
        const std::string s = text_of(*p);
        for (const char* c : choices)
            if (Strutil::iequals(s, c)) {
                value = c;
                return true;
            }
        return fail(Strutil::fmt::format("{} must be {}, not \"{}\"", name, what, s));
    }

    bool on_off(const char* name, bool& value) {
        std::string s;
        if (!choice(name, {"on", "off", "1", "0"}, s, "\"on\" or \"off\" (or 1 / 0)")) return false;
        if (!s.empty()) value = s == "on" || s == "1";
        return true;
    }
};

}  // namespace

bool writer_options_from_spec(const ImageSpec& spec, WriterOptions& options, std::string& error) {
    Reader r{spec, error};
    options = WriterOptions();
    gtri::EncodeParams& params = options.params;
    // A misspelt option would otherwise be ignored without a word.
    for (const ParamValue& p : spec.extra_attribs)
        if (Strutil::istarts_with(p.name(), "gtri:") && !is_option(p.name()) && !is_reader_attribute(p.name()))
            return r.fail(Strutil::fmt::format(
                "unknown option {} (the options are gtri:bpp, gtri:vertices, gtri:anisotropy, gtri:mesh, "
                "gtri:edges, gtri:lines, gtri:snaps, gtri:lattice, gtri:effort, gtri:metadata and compression gtri:Q)",
                p.name()));

    // compression "gtri:Q" is the quality; "gtri" alone or another format's
    // name (carried from the input file by oiiotool) is no request.
    const std::string comp = Strutil::strip(spec.get_string_attribute("compression"));
    if (Strutil::istarts_with(comp, "gtri:")) {
        double q = 0;
        if (!parse_number(comp.substr(5), q) || q < 1 || q > 100 || q != std::floor(q))
            return r.fail(Strutil::fmt::format(
                "the quality in compression \"{}\" must be a whole number from 1 to 100 (higher is better)", comp));
        params.quality = int(q);
    }
    // (A rate of a millionth of a bit a pixel stands for "above 0".)
    if (!r.number("gtri:bpp", 1e-6, 256, false, params.target_bpp, "a rate in bits per pixel above 0 and at most 256"))
        return false;
    if (params.quality > 0 && params.target_bpp > 0)
        return r.fail("give either a quality (compression gtri:Q) or a rate (gtri:bpp), not both");

    // The coded grid is at least 2 x 2 (docs/FORMAT.md), so 4 vertices always fit.
    const double grid = double(std::max(spec.width, 2)) * double(std::max(spec.height, 2));
    double vertices = 0;
    const std::string vertex_range = Strutil::fmt::format("a whole number from 4 to {:.0f} for this image", grid);
    if (!r.number("gtri:vertices", 4, grid, true, vertices, vertex_range.c_str())) return false;
    params.vertices = int(vertices);

    if (!r.number("gtri:anisotropy", 0, 4, false, params.anisotropy, "a number from 0 to 4")) return false;

    std::string mesh = "auto";
    if (!r.choice("gtri:mesh", {"auto", "adaptive", "geodesic", "delaunay"}, mesh,
                  "\"auto\", \"adaptive\", \"geodesic\" or \"delaunay\""))
        return false;
    params.mesh = mesh == "adaptive"   ? gtri::MeshMode::Adaptive
                  : mesh == "geodesic" ? gtri::MeshMode::Geodesic
                  : mesh == "delaunay" ? gtri::MeshMode::Delaunay
                                       : gtri::MeshMode::Auto;

    if (!r.on_off("gtri:edges", params.edges) || !r.on_off("gtri:lines", params.lines) ||
        !r.on_off("gtri:snaps", params.snaps))
        return false;

    std::string lattice = "auto";
    if (!r.choice("gtri:lattice", {"auto", "1", "2", "4", "8"}, lattice,
                  "\"auto\", 1, 2, 4 or 8 (pixels between vertex positions)"))
        return false;
    params.position_shift = lattice == "auto" ? -1 : lattice == "1" ? 0 : lattice == "2" ? 1 : lattice == "4" ? 2 : 3;

    std::string effort = "auto";
    if (!r.choice("gtri:effort", {"auto", "1", "2", "3"}, effort,
                  "1, 2 or 3 (3 the best compression, 1 the fastest) or \"auto\" (by size: 3 up to 2^19 pixels, "
                  "2 up to 2^23, 1 above)"))
        return false;
    params.effort = effort == "auto" ? 0 : effort[0] - '0';

    std::string metadata = "all";
    if (!r.choice("gtri:metadata", {"all", "image", "none"}, metadata,
                  "\"all\", \"image\" (all but Software, Exif:ImageHistory and HostComputer) or \"none\""))
        return false;
    options.metadata = metadata == "none" ? MetadataKept::None : metadata == "image" ? MetadataKept::Image : MetadataKept::All;

    double threads = 0;
    if (!r.number("oiio:threads", 0, 1024, true, threads, "a whole number from 0 (one per core) to 1024"))
        return false;
    params.threads = int(threads);
    return true;
}

}  // namespace gtri_plugin
