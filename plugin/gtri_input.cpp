#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/strutil.h>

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
    TypeDesc native = gtri_plugin::typedesc_of(m_info.pixel_type);
    m_spec = ImageSpec(m_info.width, m_info.height, m_info.channels, native);
    m_spec.channelnames = m_info.channel_names;
    m_spec.alpha_channel = m_info.alpha_channel;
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
    m_spec.attribute("gtri:file_bpp", float(double(m_file.size()) * 8.0 / (double(m_info.width) * m_info.height)));
    m_spec.attribute("gtri:version", m_info.version);
    m_wireframe = gtri_plugin::wireframe_requested(config.get_int_attribute("gtri:wireframe", -1));
    if (m_wireframe) m_spec.attribute("gtri:wireframe", 1);
    newspec = m_spec;
    m_decoded = m_decode_failed = false;
    return true;
}

bool GtriInput::close() {
    m_parsed.reset();  // (it refers to m_file)
    m_file.clear();
    m_file.shrink_to_fit();
    m_pixels.clear();
    m_pixels.shrink_to_fit();
    m_decoded = m_decode_failed = false;
    ioproxy_clear();
    return true;
}

bool GtriInput::decode_once() {
    if (m_decoded) return true;
    if (m_decode_failed || m_file.empty()) {
        errorfmt("gtri: no decodable image is open");
        return false;
    }
    gtri::Image img;
    gtri::FileInfo info;
    gtri::Mesh mesh;
    // OIIO's thread setting: this input's, else the global "threads" (0 there
    // too: the decoder's own choice).
    int nthreads = threads();
    if (nthreads <= 0) OIIO::getattribute("threads", nthreads);
    gtri::Status s = m_parsed ? gtri::render(*m_parsed, img, m_wireframe ? &mesh : nullptr, nthreads)
                              : gtri::decode(m_file.data(), m_file.size(), img, info, m_wireframe ? &mesh : nullptr, nthreads);
    m_parsed.reset();  // (rendered once: its memory goes)
    if (!s) {
        m_decode_failed = true;
        errorfmt("{}", s.message);
        return false;
    }
    if (m_wireframe) gtri_plugin::draw_wireframe(mesh, img);
    gtri_plugin::planar_to_native(img, m_spec.format, m_pixels, nthreads);
    m_decoded = true;
    return true;
}

bool GtriInput::read_native_scanline(int subimage, int miplevel, int y, int z, void* data) {
    return read_native_scanlines(subimage, miplevel, y, y + 1, z, data);
}

bool GtriInput::read_native_scanlines(int subimage, int miplevel, int ybegin, int yend, int z, void* data) {
    lock_guard lock(*this);
    if (subimage != 0 || miplevel != 0 || z != 0) {
        errorfmt("gtri: no subimage {} / MIP level {}", subimage, miplevel);
        return false;
    }
    // Scanline numbers count from the data window's origin.
    if (ybegin < m_spec.y || yend > m_spec.y + m_spec.height || ybegin > yend) {
        errorfmt("gtri: scanlines {}..{} out of range", ybegin, yend);
        return false;
    }
    if (!decode_once()) return false;
    const size_t row = m_spec.scanline_bytes(true);
    std::memcpy(data, m_pixels.data() + size_t(ybegin - m_spec.y) * row, size_t(yend - ybegin) * row);
    return true;
}

OIIO_NAMESPACE_END
