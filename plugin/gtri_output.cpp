#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/strutil.h>

#include <cmath>
#include <cstring>

#include "gtri_imageio.h"
#include "metadata_bridge.h"
#include "pixel_convert.h"

OIIO_NAMESPACE_BEGIN

int GtriOutput::supports(string_view feature) const {
    return feature == "tiles" || feature == "alpha" || feature == "nchannels" || feature == "ioproxy" ||
           feature == "arbitrary_metadata" || feature == "exif" || feature == "iptc";
}

bool GtriOutput::open(const std::string& name, const ImageSpec& userspec, OpenMode mode) {
    if (mode != Create) {
        errorfmt("gtri: {} does not support subimages or MIP levels", format_name());
        return false;
    }
    close();
    m_spec = userspec;
    if (m_spec.width < 1 || m_spec.height < 1) {
        errorfmt("gtri: image resolution must be at least 1x1, you asked for {}x{}", m_spec.width, m_spec.height);
        return false;
    }
    if (m_spec.depth > 1) {
        errorfmt("gtri: volume images are not supported");
        return false;
    }
    if (m_spec.nchannels < 1 || m_spec.nchannels > 4) {
        errorfmt("gtri: supports 1 to 4 channels, not {}", m_spec.nchannels);
        return false;
    }
    if (uint64_t(m_spec.width) > 65536 || uint64_t(m_spec.height) > 65536 ||
        uint64_t(m_spec.width) * uint64_t(m_spec.height) > (uint64_t(1) << 28)) {
        errorfmt("gtri: {}x{} exceeds the size limit (65536 per side, 2^28 pixels)", m_spec.width, m_spec.height);
        return false;
    }
    m_spec.set_format(gtri_plugin::native_type_for(m_spec.format));
    m_spec.channelformats.clear();
    m_spec.depth = 1;
    m_filename = name;
    ioproxy_retrieve_from_config(m_spec);
    if (!ioproxy_use_or_open(name)) return false;
    m_pixels.assign(m_spec.image_bytes(true), 0);
    m_open = true;
    return true;
}

bool GtriOutput::write_scanline(int y, int z, TypeDesc format, const void* data, stride_t xstride) {
    if (!m_open) {
        errorfmt("gtri: write_scanline on a file that is not open");
        return false;
    }
    if (y < 0 || y >= m_spec.height || z != 0) {
        errorfmt("gtri: scanline {} out of range", y);
        return false;
    }
    const void* native = to_native_scanline(format, data, xstride, m_scratch);
    const size_t row = m_spec.scanline_bytes(true);
    std::memcpy(m_pixels.data() + size_t(y) * row, native, row);
    return true;
}

bool GtriOutput::write_tile(int x, int y, int z, TypeDesc format, const void* data, stride_t xstride,
                            stride_t ystride, stride_t zstride) {
    if (!m_open) {
        errorfmt("gtri: write_tile on a file that is not open");
        return false;
    }
    return copy_tile_to_image_buffer(x, y, z, format, data, xstride, ystride, zstride, m_pixels.data());
}

static double spec_float(const ImageSpec& spec, string_view name, double dflt) {
    const ParamValue* p = spec.find_attribute(name);
    if (!p) return dflt;
    if (p->type() == TypeString) return Strutil::stod(p->get_string());
    if (p->type().basetype == TypeDesc::INT32 || p->type().basetype == TypeDesc::UINT32) return double(p->get_int());
    return double(p->get_float());
}

// An on/off attribute: "on" / "1" or "off" / "0" (any case) into `value`,
// which stays as it is when the attribute is absent; false if malformed.
static bool spec_on_off(const ImageSpec& spec, const char* name, bool& value) {
    const ParamValue* p = spec.find_attribute(name);
    if (!p) return true;
    if (p->type() != TypeString) {  // oiiotool --attrib gtri:edges 0 makes an int
        const double v = spec_float(spec, name, 0.0);
        if (v != 0 && v != 1) return false;
        value = v == 1;
        return true;
    }
    const std::string s = p->get_string();
    if (Strutil::iequals(s, "on") || s == "1") value = true;
    else if (Strutil::iequals(s, "off") || s == "0") value = false;
    else return false;
    return true;
}

bool GtriOutput::encode_and_write() {
    gtri::Image img;
    gtri_plugin::native_to_planar(m_pixels.data(), m_spec.format, m_spec.width, m_spec.height, m_spec.nchannels, img);
    gtri::EncodeInput in;
    in.image = &img;
    in.pixel_type = gtri_plugin::pixel_type_of(m_spec.format);
    in.channel_names = m_spec.channelnames;
    in.alpha_channel = m_spec.alpha_channel;
    in.metadata = gtri_plugin::metadata_from_spec(m_spec);

    gtri::EncodeParams params;
    auto comp = m_spec.decode_compression_metadata("gtri", -1);
    if (Strutil::iequals(comp.first, "gtri") && comp.second > 0) params.quality = std::min(comp.second, 100);
    params.target_bpp = spec_float(m_spec, "gtri:bpp", 0.0);
    if (!(params.target_bpp >= 0) || !std::isfinite(params.target_bpp)) {
        errorfmt("gtri: gtri:bpp must be a positive number");
        return false;
    }
    params.vertices = int(spec_float(m_spec, "gtri:vertices", 0.0));
    params.anisotropy = spec_float(m_spec, "gtri:anisotropy", params.anisotropy);
    if (m_spec.find_attribute("gtri:anisotropy") && !(params.anisotropy >= 0 && params.anisotropy <= 4)) {
        errorfmt("gtri: gtri:anisotropy must be in [0, 4]");
        return false;
    }
    std::string mesh = m_spec.get_string_attribute("gtri:mesh", "auto");
    if (Strutil::iequals(mesh, "delaunay")) params.mesh = gtri::MeshMode::Delaunay;
    else if (Strutil::iequals(mesh, "geodesic")) params.mesh = gtri::MeshMode::Geodesic;
    else if (Strutil::iequals(mesh, "adaptive")) params.mesh = gtri::MeshMode::Adaptive;
    else if (Strutil::iequals(mesh, "auto")) params.mesh = gtri::MeshMode::Auto;
    else {
        errorfmt("gtri: gtri:mesh must be \"auto\", \"adaptive\", \"geodesic\" or \"delaunay\", not \"{}\"", mesh);
        return false;
    }
    if (!spec_on_off(m_spec, "gtri:edges", params.edges) || !spec_on_off(m_spec, "gtri:lines", params.lines) ||
        !spec_on_off(m_spec, "gtri:snaps", params.snaps)) {
        errorfmt("gtri: gtri:edges, gtri:lines and gtri:snaps must be \"on\" or \"off\" (or 1 / 0)");
        return false;
    }
    // The vertex lattice's spacing in pixels (format version 7).
    // (oiiotool --attrib gtri:lattice 2 makes an int: its text form.)
    const ParamValue* lattice_attr = m_spec.find_attribute("gtri:lattice");
    const std::string lattice = lattice_attr ? lattice_attr->get_string() : std::string("auto");
    if (Strutil::iequals(lattice, "auto")) params.position_shift = -1;
    else if (lattice == "1") params.position_shift = 0;
    else if (lattice == "2") params.position_shift = 1;
    else if (lattice == "4") params.position_shift = 2;
    else if (lattice == "8") params.position_shift = 3;
    else {
        errorfmt("gtri: gtri:lattice must be \"auto\", 1, 2, 4 or 8 (pixels between vertex positions), not \"{}\"",
                 lattice);
        return false;
    }
    const double effort = spec_float(m_spec, "gtri:effort", double(params.effort));
    if (!(effort == 0 || effort == 1 || effort == 2 || effort == 3)) {
        errorfmt("gtri: gtri:effort must be 1, 2 or 3 (3 is the best compression, 1 the fastest; unset or 0: 3 "
                 "up to 2^19 pixels, 2 up to 2^23, 1 above)");
        return false;
    }
    params.effort = int(effort);
    params.threads = m_spec.get_int_attribute("oiio:threads", 0);

    std::vector<uint8_t> bytes;
    gtri::Status s = gtri::encode(in, params, bytes);
    if (!s) {
        errorfmt("{}", s.message);
        return false;
    }
    if (!iowrite(bytes.data(), bytes.size())) return false;
    return true;
}

bool GtriOutput::close() {
    if (!m_open) {
        ioproxy_clear();
        return true;
    }
    m_open = false;
    bool ok = encode_and_write();
    bool owned_file = ioproxy_opened();
    ioproxy_clear();
    // A failed encode must not leave a file behind that looks like an image.
    if (!ok && owned_file && !m_filename.empty()) Filesystem::remove(m_filename);
    m_pixels.clear();
    m_pixels.shrink_to_fit();
    return ok;
}

OIIO_NAMESPACE_END
