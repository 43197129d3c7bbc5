#include "writer_options.h"

#include "option_reader.h"

#include <OpenImageIO/strutil.h>

#include <cmath>

namespace gtri_plugin {
using namespace OIIO;

namespace {

// The attributes a gtri reader puts on the spec it reports: oiiotool carries
// them into the writer of a re-encode, where they mean nothing.
bool is_reader_attribute(string_view name) {
    for (const char* r : {"gtri:vertex_count", "gtri:triangle_count", "gtri:flip_count", "gtri:file_bpp", "gtri:texture_bytes",
                          "gtri:palette_bytes", "gtri:version", "gtri:wireframe"})
        if (Strutil::iequals(name, r)) return true;
    return false;
}

bool is_option(string_view name) {
    for (const char* o : {"gtri:bpp", "gtri:vertices", "gtri:anisotropy", "gtri:mesh", "gtri:edges", "gtri:lines",
                          "gtri:snaps", "gtri:lattice", "gtri:effort", "gtri:metadata", "gtri:transfer", "gtri:texture",
                          "gtri:palette", "gtri:report"})
        if (Strutil::iequals(name, o)) return true;
    return false;
}

}  // namespace

bool writer_options_from_spec(const ImageSpec& spec, WriterOptions& options, std::string& error) {
    OptionReader r{spec, error};
    options = WriterOptions();
    gtri::EncodeParams& params = options.params;
    // A misspelt option would otherwise be ignored without a word.
    for (const ParamValue& p : spec.extra_attribs)
        if (Strutil::istarts_with(p.name(), "gtri:") && !is_option(p.name()) && !is_reader_attribute(p.name()))
            return r.fail(Strutil::fmt::format(
                "unknown option {} (the options are gtri:bpp, gtri:vertices, gtri:anisotropy, gtri:mesh, "
                "gtri:edges, gtri:lines, gtri:snaps, gtri:lattice, gtri:effort, gtri:metadata, gtri:transfer, "
                "gtri:texture, gtri:palette, gtri:report and "
                "compression gtri:Q)",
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
        !r.on_off("gtri:snaps", params.snaps) || !r.on_off("gtri:texture", params.texture) ||
        !r.on_off("gtri:palette", params.palette) || !r.on_off("gtri:report", options.report))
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

    std::string transfer = "auto";
    if (!r.choice("gtri:transfer", {"auto", "log", "linear"}, transfer,
                  "\"auto\" (half and float colour through the PQ transfer, depth through the log transfer), "
                  "\"log\" (colour and depth through the log transfer) or \"linear\""))
        return false;
    params.transfer = transfer == "auto" ? gtri::EncodeParams::Transfer::Auto
                      : transfer == "log" ? gtri::EncodeParams::Transfer::Log
                                          : gtri::EncodeParams::Transfer::Linear;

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
