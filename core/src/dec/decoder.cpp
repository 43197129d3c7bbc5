// The decoder: container, payload, Delaunay + flips, rasterisation.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <new>
#include <string>
#include <system_error>
#include <thread>

#include "format/container.h"
#include "gtri/codec.h"
#include "format/payload.h"
#include "format/wedges.h"
#include "common/drawing_enlarge.h"
#include "common/huge_pages.h"
#include "common/plane_resample.h"
#include "common/planes.h"
#include "common/raster.h"
#include "format/palette_coder.h"
#include "format/texture_coder.h"

namespace gtri {

static void fill_info(const Container& c, size_t size, FileInfo& info) {
    info.width = int(c.header.width);
    info.height = int(c.header.height);
    info.channels = c.header.channels;
    info.pixel_type = c.header.pixel_type;
    info.channel_types.clear();
    for (int k = 0; k < c.header.channels; ++k) info.channel_types.push_back(channel_type(c.header, k));
    info.channel_names = c.channel_names;
    info.alpha_channel = (c.header.flags & kFlagAlpha) ? c.header.channels - 1 : -1;
    info.metadata = c.metadata;
    info.file_bytes = size;
    info.version = c.header.version;
    info.texture_bytes = c.texture_size;
    info.palette_bytes = c.palette_size;
}

static PlaneLayout layout_of(const Container& c) { return plane_layout_of(c.header); }

// Container, header checks and payload prefix: everything read_info reports,
// and the parsed container for decode(), so the file is parsed once.
static Status parse_file(const uint8_t* data, size_t size, Container& c, FileInfo& info) {
    Status s = parse_container(data, size, c);
    if (!s) return s;
    if ((c.header.flags & kFlagYCoCg) && c.header.channels < 3)
        return Status::failure("corrupt gtri file: colour transform on fewer than 3 channels");
    fill_info(c, size, info);
    PlaneLayout L = layout_of(c);
    PayloadPrefix prefix;
    s = read_payload_prefix(c.payload, c.payload_size, L.grid_w, L.grid_h, L.channels, prefix);
    if (!s) return s;
    info.vertices = uint32_t(prefix.vertices);
    info.flips = uint32_t(prefix.flips);
    info.triangles = uint32_t(2 * prefix.vertices - prefix.boundary - 2);
    return Status::success();
}

Status read_info(const uint8_t* data, size_t size, FileInfo& info) {
    try {
        Container c;
        return parse_file(data, size, c, info);
    } catch (const std::bad_alloc&) {
        return Status::failure("gtri: out of memory while reading the header");
    } catch (const std::exception& e) {
        return Status::failure(std::string("gtri: ") + e.what());
    }
}

// The coded triangulation with its sharp and line edges, for the caller.
static Mesh public_mesh(const TriMesh& mesh, const Payload& p) {
    Mesh out = to_mesh_with_sharp_edges(mesh, p.sharp);
    if (!p.line.empty()) {
        const std::vector<Edge> edges = interior_edges(mesh);
        for (size_t i = 0; i < edges.size(); ++i)
            if (p.line[i]) out.line_edges.push_back(edges[i]);
    }
    return out;
}

// The texture layer, if the file has one, added to the coded planes
// (`base`: the planes a spatial layer's contexts come from, if not these).
static Status add_texture(const Container& c, const PlaneLayout& L, float* planes, const float* base = nullptr) {
    if (!c.texture) return Status::success();
    return decode_texture(c.texture, c.texture_size, c.header.version, L.grid_w, L.grid_h, L.channels, planes,
                          base);
}

// The rendering of a parsed payload into `out` (allocated here unless
// `allocated`), and the mesh for the caller if asked for.
static Status render_into(const Container& c, const PlaneLayout& L, const TriMesh& mesh, const Payload& p,
                          const Wedges& wedges, int threads, bool allocated, Image& out, Mesh* mesh_out) {
    if (c.palette && !c.texture) {
        // (Version 13: a palette layer holds every pixel exactly; the mesh
        // under it need not be drawn.)
        if (!allocated) allocate_image(out, L.width, L.height, L.channels);
        Status s = decode_palette(c.palette, c.palette_size, c.header.version, L.width, L.height, L.channels, &out);
        if (!s) return s;
        if (mesh_out) *mesh_out = public_mesh(mesh, p);
        return Status::success();
    }
    // Rendering is the one stage of the decoder that splits between cores.
    if (renders_in_place(L)) {
        // (Here when it was not allocated aside, or that failed: out of
        // memory again is reported as such.)
        if (!allocated) allocate_image(out, L.width, L.height, L.channels);
        render_payload(mesh, p, &wedges, threads, out.data.data());
        Status s = add_texture(c, L, out.data.data());
        if (!s) return s;
        finish_in_place(L, out);
    } else {
        std::vector<float> planes = render_payload(mesh, p, &wedges, threads);
        Status s = add_texture(c, L, planes.data());
        if (!s) return s;
        from_coded_planes(planes, L, out);
    }
    // (Version 13: a palette layer holds every pixel exactly.)
    if (c.palette) {
        Status s = decode_palette(c.palette, c.palette_size, c.header.version, L.width, L.height, L.channels, &out);
        if (!s) return s;
    }
    if (mesh_out) *mesh_out = public_mesh(mesh, p);
    return Status::success();
}

static int render_threads(int threads) {
    return threads > 0 ? threads : int(std::min(4u, std::max(1u, std::thread::hardware_concurrency())));
}

struct ParsedFile {
    Container container;  // (its payload points into the caller's bytes)
    FileInfo info;
    PlaneLayout layout;
    Payload payload;
    TriMesh mesh;
    Wedges wedges;
};

void ParsedFileDeleter::operator()(ParsedFile* f) const { delete f; }

Status parse(const uint8_t* data, size_t size, ParsedFilePtr& out) {
    out.reset();
    try {
        ParsedFilePtr f(new ParsedFile);
        Status s = parse_file(data, size, f->container, f->info);
        if (!s) return s;
        f->layout = layout_of(f->container);
        const Container& c = f->container;
        const PlaneLayout& L = f->layout;
        s = read_payload(c.payload, c.payload_size, c.header.version, L.grid_w, L.grid_h, L.channels, f->payload,
                         f->mesh, &f->wedges, render_threads(0));
        if (!s) return s;
        if (c.palette && !(s = decode_palette(c.palette, c.palette_size, c.header.version, L.width, L.height, L.channels, nullptr)))
            return s;
        out = std::move(f);
        return Status::success();
    } catch (const std::bad_alloc&) {
        return Status::failure("gtri: out of memory while reading the file");
    } catch (const std::exception& e) {
        return Status::failure(std::string("gtri: decoder error: ") + e.what());
    }
}

const FileInfo& parsed_info(const ParsedFile& f) { return f.info; }

Status render(const ParsedFile& f, Image& out, Mesh* mesh, int threads) {
    try {
        return render_into(f.container, f.layout, f.mesh, f.payload, f.wedges, render_threads(threads), false, out,
                           mesh);
    } catch (const std::bad_alloc&) {
        return Status::failure("gtri: out of memory while decoding");
    } catch (const std::exception& e) {
        return Status::failure(std::string("gtri: decoder error: ") + e.what());
    }
}

Status render_resampled(const ParsedFile& f, int out_w, int out_h, Image& out, Mesh* mesh, int threads) {
    if (out_w < 1 || out_h < 1 || out_w > 65535 || out_h > 65535)
        return Status::failure("gtri: a read size must be 1 to 65535 pixels a side, not " + std::to_string(out_w) +
                               "x" + std::to_string(out_h));
    try {
        const PlaneLayout& L = f.layout;
        const bool smaller = out_w <= L.width && out_h <= L.height;
        // A palette file is exact at the file's size: that image
        // box-filtered (the rule of the texture layer, plane_resample.h) or
        // enlarged as a drawing, its anti-aliased edges kept sharp
        // (drawing_enlarge.h). Channels of a transfer are box-filtered as
        // the values a reader gets, the light a MIP level averages, not as
        // the transfer's (the mean of a highlight and a shadow through PQ
        // or log is far darker): the file's size decoded first.
        if (f.container.palette || (smaller && (L.log_channels || L.pq_channels))) {
            Image full;
            Status s = render_into(f.container, L, f.mesh, f.payload, f.wedges, render_threads(threads), false, full,
                                   mesh);
            if (!s) return s;
            allocate_image(out, out_w, out_h, L.channels);
            if (smaller)
                add_resampled(full.data.data(), L.width, L.height, L.channels, out_w, out_h, out.data.data());
            else
                enlarge_drawing(full.data.data(), L.width, L.height, L.channels, out_w, out_h, out.data.data());
            return Status::success();
        }
        allocate_image(out, out_w, out_h, L.channels);
        // No larger in either direction: the decode box-filtered, as OIIO
        // would filter it; else the spline's own means, sharp edges where
        // they are.
        if (smaller)
            render_payload_box(f.mesh, f.payload, &f.wedges, L.width, L.height, out_w, out_h, render_threads(threads),
                               out.data.data());
        else
            render_payload_area(f.mesh, f.payload, &f.wedges, out_w, out_h, render_threads(threads), out.data.data());
        if (f.container.texture) {
            // The layer at the file's size, then resampled onto the read's.
            PixelVector<float> texture(size_t(L.grid_w) * size_t(L.grid_h) * size_t(L.channels), 0.0f);
            // (A spatial layer's contexts are the mesh's decode at the file's size.)
            std::vector<float> base;
            if (texture_transform(f.container.texture, f.container.texture_size, f.container.header.version) ==
                TextureTransform::Spatial)
                base = render_payload(f.mesh, f.payload, &f.wedges, render_threads(threads));
            Status s = add_texture(f.container, L, texture.data(), base.empty() ? nullptr : base.data());
            if (!s) return s;
            if (L.grid_w != L.width || L.grid_h != L.height) {
                // (A padded image: its own pixels only.)
                PixelVector<float> own(size_t(L.width) * size_t(L.height) * size_t(L.channels));
                for (int c = 0; c < L.channels; ++c)
                    for (int y = 0; y < L.height; ++y)
                        for (int x = 0; x < L.width; ++x)
                            own[(size_t(c) * L.height + y) * L.width + x] =
                                texture[(size_t(c) * L.grid_h + y) * L.grid_w + x];
                texture.swap(own);
            }
            add_resampled(texture.data(), L.width, L.height, L.channels, out_w, out_h, out.data.data());
        }
        PlaneLayout scaled = L;
        scaled.width = scaled.grid_w = out_w;
        scaled.height = scaled.grid_h = out_h;
        finish_in_place(scaled, out);
        if (mesh) *mesh = public_mesh(f.mesh, f.payload);
        return Status::success();
    } catch (const std::bad_alloc&) {
        return Status::failure("gtri: out of memory while decoding");
    } catch (const std::exception& e) {
        return Status::failure(std::string("gtri: decoder error: ") + e.what());
    }
}

Status check_file(const uint8_t* data, size_t size) {
    ParsedFilePtr f;
    return parse(data, size, f);
}

Status decode(const uint8_t* data, size_t size, Image& out, FileInfo& info, Mesh* mesh_out, int threads) {
    try {
        Container c;
        Status s = parse_file(data, size, c, info);
        if (!s) return s;
        PlaneLayout L = layout_of(c);
        threads = render_threads(threads);
        // A large output image is allocated (its pages faulted in and zeroed,
        // a tenth of a 2048² decode) on a second thread while the payload is
        // read, which is serial, once read_payload leaves that core idle.
        const bool in_place = renders_in_place(L);
        const bool allocate_aside =
            in_place && threads > 1 && uint64_t(L.width) * uint64_t(L.height) * uint64_t(L.channels) >= (1u << 20);
        bool allocated = false;
        std::thread allocator;
        auto allocate = [&] {
            try {
                allocator = std::thread([&] {
                    try {
                        allocate_image(out, L.width, L.height, L.channels);
                        allocated = true;
                    } catch (...) {  // tried again below
                    }
                });
            } catch (const std::system_error&) {  // no thread to be had: below
            }
        };
        Payload p;
        TriMesh mesh;
        Wedges wedges;
        try {
            s = read_payload(c.payload, c.payload_size, c.header.version, L.grid_w, L.grid_h, L.channels, p, mesh,
                             &wedges, threads, allocate_aside ? std::function<void()>(allocate) : nullptr);
        } catch (...) {
            if (allocator.joinable()) allocator.join();
            throw;
        }
        if (allocator.joinable()) allocator.join();
        if (!s) return s;
        return render_into(c, L, mesh, p, wedges, threads, allocated, out, mesh_out);
    } catch (const std::bad_alloc&) {
        return Status::failure("gtri: out of memory while decoding");
    } catch (const std::exception& e) {
        return Status::failure(std::string("gtri: decoder error: ") + e.what());
    }
}

const char* version_string() { return "gtri 0.1.0"; }

}  // namespace gtri
