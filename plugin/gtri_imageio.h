// The OIIO adapter: ImageInput / ImageOutput for .gtri. Nothing here knows
// the codec's internals; it converts between OIIO specs/pixels and libgtri.
#pragma once
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <memory>
#include <vector>

#include "gtri/codec.h"
#include "reader_hints.h"
#include "writer_options.h"

OIIO_NAMESPACE_BEGIN

// The reader presents the file's image and, unless the hint gtri:mipmap 0
// says otherwise, its MIP chain (reader_hints.h): level 0 is the decode
// (or, with gtri:scale or gtri:resolution, the spline read at that size),
// level k the spline's mean over each pixel's footprint at
// ceil(w / 2^k) x ceil(h / 2^k), computed from the mesh. Each level is
// rendered on its first read and kept until close().
class GtriInput final : public ImageInput {
public:
    GtriInput() = default;  // cheap: OIIO builds one of every format to catalogue them
    ~GtriInput() override { close(); }
    const char* format_name() const override { return "gtri"; }
    int supports(string_view feature) const override;
    bool valid_file(const std::string& filename) const override;
    bool open(const std::string& name, ImageSpec& newspec) override;
    bool open(const std::string& name, ImageSpec& newspec, const ImageSpec& config) override;
    bool close() override;
    int current_subimage() const override { return 0; }
    int current_miplevel() const override { return m_level; }
    bool seek_subimage(int subimage, int miplevel) override;
    bool read_native_scanline(int subimage, int miplevel, int y, int z, void* data) override;
    bool read_native_scanlines(int subimage, int miplevel, int ybegin, int yend, int z, void* data) override;

private:
    ImageSpec level_spec(int level) const;
    int level_origin_y(int h) const;  // a level h rows high: its data window's first row
    bool decode_level(int level);  // called with the lock held
    std::vector<uint8_t> m_file;
    gtri::FileInfo m_info;
    gtri_plugin::ReadHints m_hints;
    gtri::ParsedFilePtr m_parsed;  // parsed in open() for a large claim, else on the first resampled read
    ImageSpec m_file_spec;         // the file's own size and windows
    int m_levels = 1;
    int m_level = 0;
    std::vector<std::vector<uint8_t>> m_pixels;  // per level: native interleaved, filled on its first read
    std::vector<bool> m_ready;
    bool m_decode_failed = false;
};

// The writer buffers the image and encodes it when its last pixels arrive
// (the last scanline or tile), so the call that completes the image reports
// a failed encode or write; the file appears only then, replacing an old one
// atomically (file_replace.h). Options are checked at open().
class GtriOutput final : public ImageOutput {
public:
    GtriOutput() = default;
    ~GtriOutput() override { close(); }
    const char* format_name() const override { return "gtri"; }
    int supports(string_view feature) const override;
    bool open(const std::string& name, const ImageSpec& spec, OpenMode mode = Create) override;
    bool close() override;
    bool write_scanline(int y, int z, TypeDesc format, const void* data, stride_t xstride) override;
    bool write_tile(int x, int y, int z, TypeDesc format, const void* data, stride_t xstride,
                    stride_t ystride, stride_t zstride) override;
    // The encode's progress goes to progress_callback (the rows themselves
    // are copied in no time); the callback's stop ends it with an error.
    bool write_image(TypeDesc format, const void* data, stride_t xstride = AutoStride,
                     stride_t ystride = AutoStride, stride_t zstride = AutoStride,
                     ProgressCallback progress_callback = nullptr, void* progress_callback_data = nullptr) override;

private:
    enum class State { Closed, Receiving, Written, Failed };
    bool receiving(const char* call);
    bool mark_received(size_t part);  // encodes once every part is there
    bool encode_and_write();
    void report(const gtri::EncodeStats& stats, double seconds) const;
    bool fail();  // the image will not be written: drop the buffer
    std::string m_filename;
    gtri_plugin::WriterOptions m_options;  // checked at open()
    std::vector<uint8_t> m_pixels;  // native interleaved, whole image
    std::vector<uint8_t> m_scratch;
    std::vector<bool> m_received;   // per scanline, or per tile of a tiled spec
    size_t m_missing = 0;           // parts not received yet
    State m_state = State::Closed;
    ProgressCallback m_progress = nullptr;  // set during write_image only
    void* m_progress_data = nullptr;
};

OIIO_NAMESPACE_END
