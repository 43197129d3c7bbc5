#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>

#include "file_replace.h"
#include "gtri_imageio.h"
#include "metadata_bridge.h"
#include "pixel_convert.h"

OIIO_NAMESPACE_BEGIN

int GtriOutput::supports(string_view feature) const {
    return feature == "tiles" || feature == "alpha" || feature == "nchannels" || feature == "ioproxy" ||
           feature == "origin" || feature == "negativeorigin" || feature == "displaywindow" ||
           feature == "arbitrary_metadata" || feature == "exif" || feature == "iptc" || feature == "channelformats";
}

bool GtriOutput::open(const std::string& name, const ImageSpec& userspec, OpenMode mode) {
    close();
    if (mode != Create) {
        errorfmt("gtri: {} does not support subimages or MIP levels", format_name());
        return false;
    }
    m_spec = userspec;
    if (m_spec.width < 1 || m_spec.height < 1) {
        errorfmt("gtri: image resolution must be at least 1x1, you asked for {}x{}", m_spec.width, m_spec.height);
        return false;
    }
    if (m_spec.depth > 1) {
        errorfmt("gtri: volume images are not supported");
        return false;
    }
    if (m_spec.nchannels < 1 || m_spec.nchannels > 64) {
        errorfmt("gtri: supports 1 to 64 channels, not {}", m_spec.nchannels);
        return false;
    }
    if (uint64_t(m_spec.width) > 65536 || uint64_t(m_spec.height) > 65536 ||
        uint64_t(m_spec.width) * uint64_t(m_spec.height) > (uint64_t(1) << 28)) {
        errorfmt("gtri: {}x{} exceeds the size limit (65536 per side, 2^28 pixels)", m_spec.width, m_spec.height);
        return false;
    }
    // (The encoder's limit, checked before the pixels are buffered.)
    if (uint64_t(m_spec.width) * uint64_t(m_spec.height) * uint64_t(m_spec.nchannels) > (uint64_t(1) << 28)) {
        errorfmt("gtri: {}x{} with {} channels exceeds the encoder's limit of 2^28 samples (pixels x channels)",
                 m_spec.width, m_spec.height, m_spec.nchannels);
        return false;
    }
    std::string problem;
    if (!gtri_plugin::writer_options_from_spec(m_spec, m_options, problem)) {
        errorfmt("{}", problem);
        return false;
    }
    // (Each channel in its own type where they differ: a render's half
    // colour beside float depth, version 13.)
    gtri_plugin::set_native_formats(m_spec);
    m_spec.depth = 1;
    m_spec.z = 0;
    m_filename = name;
    ioproxy_retrieve_from_config(m_spec);
    // The file itself is created only when the image is complete; a target
    // that cannot take it is refused now, before the pixels and the encode.
    if (!ioproxy() && !(problem = gtri_plugin::target_problem(name)).empty()) {
        errorfmt("gtri: {}", problem);
        return false;
    }
    m_pixels.assign(m_spec.image_bytes(true), 0);
    if (m_spec.tile_width > 0 && m_spec.tile_height > 0) {
        const size_t tiles_x = size_t((m_spec.width + m_spec.tile_width - 1) / m_spec.tile_width);
        const size_t tiles_y = size_t((m_spec.height + m_spec.tile_height - 1) / m_spec.tile_height);
        m_received.assign(tiles_x * tiles_y, false);
    } else {
        m_received.assign(size_t(m_spec.height), false);
    }
    m_missing = m_received.size();
    m_state = State::Receiving;
    return true;
}

bool GtriOutput::receiving(const char* call) {
    if (m_state == State::Receiving) return true;
    if (m_state == State::Written) errorfmt("gtri: {} after the image was complete and written", call);
    else if (m_state == State::Failed) errorfmt("gtri: {} after an earlier failure; nothing will be written", call);
    else errorfmt("gtri: {} on a file that is not open", call);
    return false;
}

bool GtriOutput::fail() {
    m_state = State::Failed;
    m_pixels.clear();
    m_pixels.shrink_to_fit();
    return false;
}

bool GtriOutput::mark_received(size_t part) {
    if (!m_received[part]) {
        m_received[part] = true;
        --m_missing;
    }
    if (m_missing > 0) return true;
    // (encode_and_write lets the pixels go once it has them planar.)
    if (!encode_and_write()) return fail();
    m_state = State::Written;
    return true;
}

bool GtriOutput::write_scanline(int y, int z, TypeDesc format, const void* data, stride_t xstride) {
    if (!receiving("write_scanline")) return false;
    if (m_spec.tile_width > 0) {
        errorfmt("gtri: write_scanline on an image opened as tiled");
        return fail();
    }
    const int row = y - m_spec.y;  // scanline numbers count from the data window's origin
    if (row < 0 || row >= m_spec.height || z != m_spec.z) {
        errorfmt("gtri: scanline {} is outside the image (rows {} to {})", y, m_spec.y, m_spec.y + m_spec.height - 1);
        return fail();
    }
    const void* native = to_native_scanline(format, data, xstride, m_scratch);
    const size_t bytes = m_spec.scanline_bytes(true);
    std::memcpy(m_pixels.data() + size_t(row) * bytes, native, bytes);
    return mark_received(size_t(row));
}

bool GtriOutput::write_tile(int x, int y, int z, TypeDesc format, const void* data, stride_t xstride,
                            stride_t ystride, stride_t zstride) {
    if (!receiving("write_tile")) return false;
    const int tx = x - m_spec.x, ty = y - m_spec.y;
    if (m_spec.tile_width <= 0 || m_spec.tile_height <= 0 || tx < 0 || ty < 0 || tx >= m_spec.width ||
        ty >= m_spec.height || tx % m_spec.tile_width != 0 || ty % m_spec.tile_height != 0 || z != m_spec.z) {
        errorfmt("gtri: no tile starts at ({}, {})", x, y);
        return fail();
    }
    if (m_spec.channelformats.empty()) {
        if (!copy_tile_to_image_buffer(x, y, z, format, data, xstride, ystride, zstride, m_pixels.data()))
            return fail();
    } else {
        // OIIO's copy into the buffer assumes one type for every channel:
        // the tile in the file's per-channel layout first, then its rows.
        const uint8_t* native = static_cast<const uint8_t*>(
            to_native_tile(format, data, xstride, ystride, zstride, m_scratch, 0, x, y, z));
        const size_t pixel = m_spec.pixel_bytes(true);
        const size_t cols = size_t(std::min(m_spec.tile_width, m_spec.width - tx));
        const size_t rows = size_t(std::min(m_spec.tile_height, m_spec.height - ty));
        for (size_t r = 0; r < rows; ++r)
            std::memcpy(m_pixels.data() + ((size_t(ty) + r) * size_t(m_spec.width) + size_t(tx)) * pixel,
                        native + r * size_t(m_spec.tile_width) * pixel, cols * pixel);
    }
    const size_t tiles_x = size_t((m_spec.width + m_spec.tile_width - 1) / m_spec.tile_width);
    return mark_received(size_t(ty / m_spec.tile_height) * tiles_x + size_t(tx / m_spec.tile_width));
}

bool GtriOutput::write_image(TypeDesc format, const void* data, stride_t xstride, stride_t ystride, stride_t zstride,
                             ProgressCallback progress_callback, void* progress_callback_data) {
    m_progress = progress_callback;
    m_progress_data = progress_callback_data;
    const bool ok = ImageOutput::write_image(format, data, xstride, ystride, zstride, nullptr, nullptr);
    m_progress = nullptr;
    m_progress_data = nullptr;
    return ok;
}

bool GtriOutput::encode_and_write() {
    gtri::Image img;
    const std::vector<TypeDesc> types = gtri_plugin::channel_formats(m_spec);
    gtri_plugin::native_to_planar(m_pixels.data(), types, m_spec.width, m_spec.height, img);
    m_pixels.clear();
    m_pixels.shrink_to_fit();
    gtri::EncodeInput in;
    in.image = &img;
    in.pixel_type = gtri_plugin::pixel_type_of(m_spec.format);
    if (!m_spec.channelformats.empty())
        for (TypeDesc t : types) in.channel_types.push_back(gtri_plugin::pixel_type_of(t));
    in.channel_names = m_spec.channelnames;
    in.alpha_channel = m_spec.alpha_channel;
    in.metadata = gtri_plugin::metadata_from_spec(m_spec, m_options.metadata);

    gtri::EncodeParams params = m_options.params;
    if (m_progress) {
        ProgressCallback callback = m_progress;
        void* data = m_progress_data;
        params.progress = [callback, data](float done) { return callback(data, done); };
    }
    std::vector<uint8_t> bytes;
    gtri::EncodeStats stats;
    const auto start = std::chrono::steady_clock::now();
    gtri::Status s = gtri::encode(in, params, bytes, &stats);
    if (!s) {
        errorfmt("{}", s.message);
        return false;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (Filesystem::IOProxy* io = ioproxy()) {  // the application's own destination
        if (io->write(bytes.data(), bytes.size()) != bytes.size()) {
            errorfmt("gtri: could not write {} bytes to \"{}\"{}", bytes.size(), m_filename,
                     io->error().empty() ? std::string() : ": " + io->error());
            return false;
        }
    } else {
        std::string error;
        if (!gtri_plugin::write_file_replacing(m_filename, bytes.data(), bytes.size(), error)) {
            errorfmt("gtri: {}", error);
            return false;
        }
    }
    // (Only once the bytes are where they belong: a failed write says so, not "wrote".)
    if (m_options.report) report(stats, seconds);
    return true;
}

// gtri:report: what the encode achieved, for a user at a terminal (oiiotool
// has no channel for a plugin's news; the file itself keeps no PSNR, whose
// bytes would be the image's).
void GtriOutput::report(const gtri::EncodeStats& stats, double seconds) const {
    const double bpp = double(stats.bytes) * 8.0 / (double(m_spec.width) * double(m_spec.height));
    const std::string psnr = stats.psnr >= 99.0 ? std::string("exact") : Strutil::fmt::format("PSNR {:.2f} dB", stats.psnr);
    // (No file name: oiiotool writes to a temporary name it renames after.)
    std::fprintf(stderr, "gtri: wrote %dx%d in %zu bytes (%.4f bpp), %s, %u vertices, in %.2f s\n", m_spec.width,
                 m_spec.height, stats.bytes, bpp, psnr.c_str(), stats.vertices, seconds);
}

bool GtriOutput::close() {
    const State state = m_state;
    const size_t parts = m_received.size();
    m_state = State::Closed;
    m_pixels.clear();
    m_pixels.shrink_to_fit();
    m_received.clear();
    ioproxy_clear();
    switch (state) {
    case State::Closed:
    case State::Written: return true;
    case State::Failed:
        errorfmt("gtri: \"{}\" was not written (an earlier call failed)", m_filename);
        return false;
    case State::Receiving:
        errorfmt("gtri: \"{}\" was closed before all its pixels were written ({} of {} {} missing); nothing was "
                 "written",
                 m_filename, m_missing, parts, m_spec.tile_width > 0 ? "tiles" : "scanlines");
        return false;
    }
    return true;
}

OIIO_NAMESPACE_END
