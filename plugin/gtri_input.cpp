#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "gtri_imageio.h"
#include "metadata_bridge.h"
#include "pixel_convert.h"
#include "wireframe.h"

OIIO_NAMESPACE_BEGIN

// Files larger than this are not .gtri files we wrote (the container's
// dimension limits keep real files far smaller).
static constexpr int64_t kMaxFileBytes = int64_t(1) << 31;
// Claims of this many samples and more (64 MB as float) are checked in open().
static constexpr uint64_t kCheckedClaimSamples = uint64_t(1) << 24;

int GtriInput::supports(string_view feature) const {
    return feature == "ioproxy" || feature == "arbitrary_metadata" || feature == "exif" ||
           feature == "iptc";
}

bool GtriInput::valid_file(const std::string& filename) const {
    Filesystem::IOFile f(filename, Filesystem::IOProxy::Read);
    uint8_t magic[4] = {0, 0, 0, 0};
    return f.opened() && f.read(magic, 4) == 4 && std::memcmp(magic, "GTRI", 4) == 0;
}

bool GtriInput::open(const std::string& name, ImageSpec& newspec) {
    return open(name, newspec, ImageSpec());
}

bool GtriInput::open(const std::string& name, ImageSpec& newspec, const ImageSpec& config) {
    close();
    ioproxy_retrieve_from_config(config);
    if (!ioproxy_use_or_open(name)) return false;
    Filesystem::IOProxy* io = ioproxy();
    const int64_t size = int64_t(io->size());
    if (size < 4) {
        errorfmt("\"{}\" is not a gtri file (too short)", name);
        close();
        return false;
    }
    if (size > kMaxFileBytes) {
        errorfmt("\"{}\" is too large to be a gtri file", name);
        close();
        return false;
    }
    // Magic first, so files of other formats are turned away fast.
    uint8_t magic[4];
    if (io->pread(magic, 4, 0) != 4 || std::memcmp(magic, "GTRI", 4) != 0) {
        errorfmt("\"{}\" is not a gtri file (bad magic number)", name);
        close();
        return false;
    }
    m_file.resize(size_t(size));
    if (io->pread(m_file.data(), size_t(size), 0) != size_t(size)) {
        errorfmt("\"{}\": read error", name);
        close();
        return false;
    }
    gtri::Status s = gtri::read_info(m_file.data(), m_file.size(), m_info);
    if (!s) {
        errorfmt("\"{}\": {}", name, s.message);
        close();
        return false;
    }
    // A reader allocates for the size the header claims as soon as open()
    // reports it; above this many samples the claim is first checked
    // against the payload (positions, connectivity, coefficients), so that
    // a damaged or hostile header cannot make it allocate gigabytes.
    const uint64_t samples = uint64_t(m_info.width) * uint64_t(m_info.height) * uint64_t(m_info.channels);
    if (samples >= kCheckedClaimSamples && !(s = gtri::parse(m_file.data(), m_file.size(), m_parsed))) {
        errorfmt("\"{}\": {}", name, s.message);
        close();
        return false;
    }
    std::string error;
    if (!gtri_plugin::reader_hints_from_config(config, m_info.width, m_info.height, m_hints, error)) {
        errorfmt("\"{}\": {}", name, error);
        close();
        return false;
    }
    TypeDesc native = gtri_plugin::typedesc_of(m_info.pixel_type);
    m_spec = ImageSpec(m_info.width, m_info.height, m_info.channels, native);
    // (Version 13: channels of different types, each presented in its own.)
    for (gtri::PixelType t : m_info.channel_types)
        if (t != m_info.pixel_type) {
            for (gtri::PixelType u : m_info.channel_types) m_spec.channelformats.push_back(gtri_plugin::typedesc_of(u));
            break;
        }
    m_spec.channelnames = m_info.channel_names;
    m_spec.alpha_channel = m_info.alpha_channel;
    // A file marks alpha only when it is the last channel; elsewhere (a
    // render's R,G,B,A,Z,...) it and depth are known by name, as OIIO's
    // OpenEXR reader knows them.
    for (int c = 0; c < m_spec.nchannels; ++c) {
        const std::string& n = m_spec.channelnames[size_t(c)];
        if (m_spec.alpha_channel < 0 && (n == "A" || n == "Alpha")) m_spec.alpha_channel = c;
        if (m_spec.z_channel < 0 && (n == "Z" || n == "Depth")) m_spec.z_channel = c;
    }
    gtri_plugin::metadata_to_spec(m_info.metadata, m_spec);
    m_spec.attribute("compression", "gtri");
    m_spec.attribute("oiio:BitsPerSample", int(native.size() * 8));
    // What the file holds, under names the writer does not read: oiiotool
    // carries a reader's attributes into the writer, and gtri:vertices or
    // gtri:bpp there would make a re-encode copy this file's vertex count or
    // rate instead of choosing its own.
    m_spec.attribute("gtri:vertex_count", int(m_info.vertices));
    m_spec.attribute("gtri:triangle_count", int(m_info.triangles));
    m_spec.attribute("gtri:flip_count", int(m_info.flips));
    // (Version 12: the texture layer's share of the file, when it has one.)
    if (m_info.texture_bytes > 0) m_spec.attribute("gtri:texture_bytes", int(m_info.texture_bytes));
    // (Version 13: the palette layer's, when every pixel is held exactly.)
    if (m_info.palette_bytes > 0) m_spec.attribute("gtri:palette_bytes", int(m_info.palette_bytes));
    m_spec.attribute("gtri:file_bpp", float(double(m_file.size()) * 8.0 / (double(m_info.width) * m_info.height)));
    m_spec.attribute("gtri:version", m_info.version);
    if (m_hints.wireframe) m_spec.attribute("gtri:wireframe", 1);
    m_file_spec = m_spec;
    m_spec = level_spec(0);
    m_levels = gtri_plugin::mip_level_count(m_hints);
    m_level = 0;
    m_pixels.assign(size_t(m_levels), {});
    m_ready.assign(size_t(m_levels), false);
    m_decode_failed = false;
    newspec = m_spec;
    return true;
}

bool GtriInput::close() {
    m_parsed.reset();  // (it refers to m_file)
    m_file.clear();
    m_file.shrink_to_fit();
    m_pixels.clear();
    m_ready.clear();
    m_levels = 1;
    m_level = 0;
    m_decode_failed = false;
    ioproxy_clear();
    return true;
}

int GtriInput::level_origin_y(int h) const {
    return h == m_file_spec.height ? m_file_spec.y : int(std::floor(m_file_spec.y * (double(h) / m_file_spec.height)));
}

ImageSpec GtriInput::level_spec(int level) const {
    int w = 0, h = 0;
    gtri_plugin::mip_level_size(m_hints, level, w, h);
    ImageSpec spec = m_file_spec;
    if (w == spec.width && h == spec.height) return spec;
    // The same picture in other pixels: its windows and its resolution
    // (pixels per inch) scaled with it.
    const double fx = double(w) / spec.width, fy = double(h) / spec.height;
    spec.x = int(std::floor(spec.x * fx));
    spec.y = level_origin_y(h);
    spec.full_x = int(std::floor(spec.full_x * fx));
    spec.full_y = int(std::floor(spec.full_y * fy));
    spec.full_width = std::max(1, int(std::lround(spec.full_width * fx)));
    spec.full_height = std::max(1, int(std::lround(spec.full_height * fy)));
    spec.width = w;
    spec.height = h;
    for (const char* res : {"XResolution", "YResolution"}) {
        const float r = spec.get_float_attribute(res, 0.0f);
        if (r > 0) spec.attribute(res, float(r * (res[0] == 'X' ? fx : fy)));
    }
    return spec;
}

bool GtriInput::seek_subimage(int subimage, int miplevel) {
    lock_guard lock(*this);
    if (subimage != 0 || miplevel < 0 || miplevel >= m_levels || m_file.empty()) return false;
    if (miplevel != m_level) {
        m_spec = level_spec(miplevel);
        m_level = miplevel;
    }
    return true;
}

bool GtriInput::decode_level(int level) {
    if (m_ready[size_t(level)]) return true;
    if (m_decode_failed || m_file.empty()) {
        errorfmt("gtri: no decodable image is open");
        return false;
    }
    gtri::Image img;
    gtri::FileInfo info;
    gtri::Mesh mesh;
    gtri::Mesh* want_mesh = m_hints.wireframe ? &mesh : nullptr;
    // OIIO's thread setting: this input's, else the global "threads" (0 there
    // too: the decoder's own choice).
    int nthreads = threads();
    if (nthreads <= 0) OIIO::getattribute("threads", nthreads);
    gtri::Status s;
    if (level == 0 && !m_hints.resampled) {
        s = m_parsed ? gtri::render(*m_parsed, img, want_mesh, nthreads)
                     : gtri::decode(m_file.data(), m_file.size(), img, info, want_mesh, nthreads);
        if (m_levels == 1) m_parsed.reset();  // (nothing else to render from it: its memory goes)
    } else {
        // Another size: from the parsed file, kept for the other levels.
        if (!m_parsed) s = gtri::parse(m_file.data(), m_file.size(), m_parsed);
        int w = 0, h = 0;
        gtri_plugin::mip_level_size(m_hints, level, w, h);
        if (s) s = gtri::render_resampled(*m_parsed, w, h, img, want_mesh, nthreads);
    }
    if (!s) {
        m_decode_failed = true;
        errorfmt("{}", s.message);
        return false;
    }
    if (m_hints.wireframe) gtri_plugin::draw_wireframe(mesh, img, m_info.width, m_info.height);
    gtri_plugin::planar_to_native(img, gtri_plugin::channel_formats(m_file_spec), m_pixels[size_t(level)], nthreads);
    m_ready[size_t(level)] = true;
    return true;
}

bool GtriInput::read_native_scanline(int subimage, int miplevel, int y, int z, void* data) {
    return read_native_scanlines(subimage, miplevel, y, y + 1, z, data);
}

bool GtriInput::read_native_scanlines(int subimage, int miplevel, int ybegin, int yend, int z, void* data) {
    lock_guard lock(*this);
    if (subimage != 0 || miplevel < 0 || miplevel >= m_levels || z != 0) {
        errorfmt("gtri: no subimage {} / MIP level {}", subimage, miplevel);
        return false;
    }
    // (The level's rows without a copy of its spec and metadata per call.)
    int w = 0, h = 0;
    gtri_plugin::mip_level_size(m_hints, miplevel, w, h);
    const int y0 = level_origin_y(h);
    // Scanline numbers count from the data window's origin.
    if (ybegin < y0 || yend > y0 + h || ybegin > yend) {
        errorfmt("gtri: scanlines {}..{} out of range", ybegin, yend);
        return false;
    }
    if (!decode_level(miplevel)) return false;
    const size_t row = size_t(w) * m_file_spec.pixel_bytes(true);
    std::memcpy(data, m_pixels[size_t(miplevel)].data() + size_t(ybegin - y0) * row, size_t(yend - ybegin) * row);
    return true;
}

OIIO_NAMESPACE_END
