// gtri — image codec on anisotropic geodesic triangulations.
// Public entry points of libgtri. Nothing here throws: every call reports
// failure through Status. Pixels are planar float; nominal range [0,1] per
// channel (uint8/uint16 data are normalised by the caller, float/half data
// are passed as they are).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace gtri {

enum class PixelType : uint8_t { UInt8 = 0, UInt16 = 1, Half = 2, Float = 3 };

struct Status {
    bool ok = true;
    std::string message;
    static Status success() { return {}; }
    static Status failure(std::string m) { return {false, std::move(m)}; }
    explicit operator bool() const { return ok; }
};

// Planar float image: sample (x, y) of channel c is data[(c*height + y)*width + x].
struct Image {
    int width = 0, height = 0, channels = 0;
    std::vector<float> data;
    void resize(int w, int h, int c) {
        width = w; height = h; channels = c;
        data.assign(size_t(w) * size_t(h) * size_t(c), 0.0f);
    }
    float* plane(int c) { return data.data() + size_t(c) * width * height; }
    const float* plane(int c) const { return data.data() + size_t(c) * width * height; }
};

// One image attribute carried through the file untouched (OIIO attributes,
// ICC profile, ...). The core does not interpret it.
enum class MetaType : uint8_t { Int32 = 1, Float32 = 2, String = 3, Bytes = 4 };
struct MetaItem {
    std::string name;
    std::string type_hint;              // the writer's type name (e.g. OIIO's "matrix"), may be empty
    MetaType type = MetaType::String;
    std::vector<int32_t> ints;          // Int32
    std::vector<float> floats;          // Float32
    std::vector<std::string> strings;   // String
    std::vector<uint8_t> bytes;         // Bytes
    bool operator==(const MetaItem& o) const {
        return name == o.name && type_hint == o.type_hint && type == o.type && ints == o.ints &&
               floats == o.floats && strings == o.strings && bytes == o.bytes;
    }
};

// A triangulation with integer vertex positions (pixel-centre coordinates).
struct Mesh {
    std::vector<std::array<int32_t, 2>> vertices;   // (x, y)
    std::vector<std::array<int32_t, 3>> triangles;  // counter-clockwise in (x right, y down)
    std::vector<std::array<int32_t, 2>> sharp_edges;  // (a, b), a < b: the spline jumps across them
    std::vector<std::array<int32_t, 2>> line_edges;   // (a, b), a < b: one-pixel lines of their own value
};

// What the header and the payload prefix say, without decoding pixels.
struct FileInfo {
    int width = 0, height = 0, channels = 0;
    PixelType pixel_type = PixelType::UInt8;   // the widest of channel_types
    std::vector<PixelType> channel_types;      // one per channel (format version 13 lets them differ)
    std::vector<std::string> channel_names;
    int alpha_channel = -1;
    std::vector<MetaItem> metadata;
    uint32_t vertices = 0, triangles = 0, flips = 0;
    size_t file_bytes = 0;
    size_t texture_bytes = 0;  // the texture layer's chunk body (version 12), 0 without one
    size_t palette_bytes = 0;  // the palette layer's chunk body (version 13), 0 without one
    int version = 0;
};

// Geodesic: the paper (farthest point meshing, geodesic Voronoi dual, flips).
// Delaunay: the Delaunay triangulation of the same samples (paper's Fig. 3).
// Adaptive: error-driven vertices on a Delaunay mesh (beyond the paper).
// Auto: adaptive (with and without sharp edges, two seed densities) and
// geodesic meshes all tried; the best kept (encoder.cpp, encode()).
enum class MeshMode : uint8_t { Geodesic = 0, Delaunay = 1, Adaptive = 2, Auto = 3 };

// The PSNR (dB, peak 1, all channels of the decoded pixels in the file's
// pixel type) that quality Q asks for: 15 + 0.35 Q, so Q 50 is 32.5 dB and
// Q 100 is 50 dB. Encoding at Q gives the smallest file the search finds
// with a PSNR in [quality_psnr(Q), quality_psnr(Q + 1)), so a higher Q never
// gives a lower PSNR.
double quality_psnr(int quality);

struct EncodeParams {
    // 1..100, higher is better (quality_psnr); -1: none. Without a rate,
    // a quality or a vertex count the encoder aims at 0.16 bpp for the
    // pixels (at least 512 bytes), each for every group of up to four
    // channels, plus the metadata's bytes.
    int quality = -1;
    double target_bpp = 0.0;   // > 0: the file never exceeds bpp*w*h/8 bytes
    int vertices = 0;          // > 0: exact vertex count
    // alpha of the paper's eq. 5 (0 = isotropic); negative: the mode's
    // default. The paper finds 0.75 best; for the geodesic meshes 1.5
    // measures better at every vertex count of its Fig. 3 on camera and
    // phantom (bench/RESULTS.md, Fig. 4), while the adaptive mesh (which only
    // seeds from the metric) does better with 0.75. Auto's geodesic
    // candidates use 1.0, which measures better under rate control.
    double anisotropy = -1.0;
    MeshMode mesh = MeshMode::Auto;  // the winner on the benchmark (bench/RESULTS.md)
    // Sharp edges (format version 2): mesh edges the spline may jump across,
    // proposed where fitting each side alone shows a step of at least
    // edge_threshold (unit value range) and kept where the error they remove
    // is worth their bits at the chosen step. Off: the paper's continuous spline.
    bool edges = true;
    double edge_threshold = 0.05;
    // Line edges (format version 5): edges whose one-pixel digital line takes
    // values of its own (thin outlines), kept where the error they remove is
    // worth their bits: under a rate, on the mesh and step its search chose
    // (the budget filled again with lines, kept if better; not at effort 1);
    // with a vertex count; not under a quality alone. Off: no line edges.
    bool lines = true;
    // Snapped quantiser levels (format version 6): the lattice levels
    // nearest the image's most frequent exact values (flat colours) moved
    // onto them where that pays, so flat regions decode to their colour.
    bool snaps = true;
    // The transfers the half and float channels are fitted, quantised and
    // measured through, so that their error means what it looks like; the
    // file names each channel's. Auto: colour (channels named R, G, B, Y, or
    // ending in .R, ...) through the PQ transfer (format version 17: SMPTE
    // ST 2084 with 1.0 = 100 cd/m^2, an HDR display's perceptual scale)
    // when all the colour values lie in [0, 100], else through the log transfer;
    // depth (Z, Depth, depth) through the log transfer (format version 11:
    // T(v) = sign(v) log2(1 + |v| 2^14) / log2(1 + 2^14), error relative to
    // the value). Log: colour and depth through the log transfer (what
    // encoders before version 17 did). Linear: every channel as it is.
    enum class Transfer { Auto, Log, Linear };
    Transfer transfer = Transfer::Auto;
    // The texture layer (format version 12): under a rate, with MeshMode::Auto,
    // the budget also spent as a mesh plus the wavelet-coded residual of its
    // spline (the mesh on none or part of the budget), kept when its PSNR is
    // higher: photographs and textured regions. Off: the mesh alone.
    bool texture = true;
    // The palette layer (format version 13): an image of at most 256
    // distinct pixels (a mask, an id pass, a flat drawing) written exactly,
    // as its colours and a map of them, when that file fits: under a rate
    // before the mesh search (nothing can beat it), without a rate or a
    // quality likewise when it is within the default's budget, else when
    // it is no larger than the search's file. Not under a
    // quality (its PSNR is above every quality's window). Off: never.
    bool palette = true;
    // Vertex lattice (format version 7): the vertices on every
    // 2^position_shift-th pixel column and row (and the last), which saves
    // about two bits a vertex where single-pixel placement is not needed.
    // 0: every pixel; 1: every other; 2, 3: every 4th, 8th. -1:
    // MeshMode::Auto at efforts 2 and 3 tries its adaptive candidates and
    // one geodesic one on 0 and 1 below 0.15 bpp (under a rate), and a
    // winner on 1 on the coarser lattices while they win; effort 1 and a
    // single mesh mode take 0.
    int position_shift = -1;
    // Worker threads: for the mesh candidates of MeshMode::Auto, or for the
    // per-triangle work of a candidate that runs alone (one mesh mode, one
    // effort-1 candidate, large images); 0: one per core. The file is the
    // same for every value.
    int threads = 0;
    // How hard MeshMode::Auto searches (1..3): 3 tries every mesh candidate
    // and keeps the best; 2 the three that win most often (about 0.6 of the
    // time); 1 one candidate (about 0.15 of the time), and the adaptive
    // mesh's geodesic seeds drawn at half resolution. 0: by size, 3 up to
    // 2^19 pixels (724 x 724), 2 up to 2^23 (2896 x 2896; as good as 3
    // there), 1 above (where it is also the better). At 1, 2 and by size,
    // an image with under a tenth of its 8 x 8 blocks flat that is a
    // photograph at up to 256 x 256 (the texture layer over four corners
    // ahead of effort 1's mesh by 1 dB on the image reduced) gets the layer
    // over four corners without a mesh; 3 asked for by name always
    // searches (docs/ENCODER.md, "The photograph shortcut").
    // bench/RESULTS.md gives each level's rate-distortion and speed.
    int effort = 0;
    // Progress: called with the share of the encode done so far (0 to 1,
    // never decreasing), one call at a time, from the calling thread or a
    // worker. Returning true stops the encode: encode() then fails with
    // "gtri: the encode was stopped". Empty: no reports.
    std::function<bool(float done)> progress;
};

struct EncodeStats {
    uint32_t vertices = 0, triangles = 0, flips = 0;
    size_t bytes = 0;
    size_t position_bits = 0, connectivity_bits = 0, coefficient_bits = 0, sharp_edge_bits = 0, line_bits = 0;
    size_t texture_bits = 0;  // the texture layer's chunk body (format version 12), 0 without one
    size_t palette_bits = 0;  // the palette layer's chunk body (format version 13), 0 without one
    uint32_t unknowns = 0;  // coded values per channel: vertices + extra wedges
    double psnr = 0.0;  // of the decoded result against the input, peak 1
    bool mesh_fallback = false;  // the geodesic dual needed the fallback (meshing.h)
    uint32_t repairs = 0;        // vertices the meshing repairs added
    int position_shift = 0;      // the vertex lattice (EncodeParams::position_shift)
    Mesh mesh;          // the coded triangulation, as the decoder rebuilds it
};

struct EncodeInput {
    const Image* image = nullptr;
    PixelType pixel_type = PixelType::UInt8;   // the original type, remembered in the file
    // Per channel (a render's half colour beside float depth), remembered
    // in the file: it decides, like pixel_type, which channels take the log
    // transfer and how the error is measured. Empty: every channel pixel_type.
    std::vector<PixelType> channel_types;
    std::vector<std::string> channel_names;    // empty: standard names
    int alpha_channel = -1;
    std::vector<MetaItem> metadata;
};

// Channel c's pixel type in an input.
inline PixelType channel_type(const EncodeInput& in, int c) {
    return in.channel_types.empty() ? in.pixel_type : in.channel_types[size_t(c)];
}

Status encode(const EncodeInput& in, const EncodeParams& params,
              std::vector<uint8_t>& out, EncodeStats* stats = nullptr);

// Parses the header and the chunk directory only (cheap).
Status read_info(const uint8_t* data, size_t size, FileInfo& info);

// A file parsed in full (positions, connectivity, coefficients) but not
// rendered: what decode() reads before it renders, kept. It refers to the
// file's bytes, which must outlive it.
struct ParsedFile;
struct ParsedFileDeleter {
    void operator()(ParsedFile* f) const;
};
using ParsedFilePtr = std::unique_ptr<ParsedFile, ParsedFileDeleter>;
// Success exactly when decode() would succeed, in memory that grows with
// the vertex count, not with the claimed image size: a reader runs it
// before it allocates for a large claimed size, then renders from it.
Status parse(const uint8_t* data, size_t size, ParsedFilePtr& out);
const FileInfo& parsed_info(const ParsedFile& f);
// The pixels (and mesh) decode() gives, from a parsed file.
Status render(const ParsedFile& f, Image& out, Mesh* mesh = nullptr, int threads = 0);
// The image read at another size: out_w x out_h pixels (each 1 ... 65535)
// over the same picture, each the mean of the decoded spline over its
// footprint (the image's area divided evenly among the output pixels),
// computed from the mesh: sharp edges stay sharp at any size, anti-aliased
// at the output's pixels. For scaled reads and MIP levels; render() is the
// file's own size (its pixels are the spline at their centres).
// `mesh` (optional) receives the triangulation, in the file's pixels.
Status render_resampled(const ParsedFile& f, int out_w, int out_h, Image& out, Mesh* mesh = nullptr,
                        int threads = 0);
// parse() without keeping the result.
Status check_file(const uint8_t* data, size_t size);

// Full decode. `mesh` (optional) receives the rebuilt triangulation.
// `threads`: how many threads the rendering may use (0: one per core, at
// most 4); the pixels are the same for every value.
Status decode(const uint8_t* data, size_t size, Image& out, FileInfo& info,
              Mesh* mesh = nullptr, int threads = 0);

const char* version_string();

}  // namespace gtri
