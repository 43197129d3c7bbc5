// Small helpers shared by the unit tests: synthetic images and PSNR.
#pragma once
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "gtri/codec.h"
#include "common/mesh.h"

namespace gtri_test {

inline gtri::Image make_image(int w, int h, int c, const std::function<float(int, int, int)>& f) {
    gtri::Image img;
    img.resize(w, h, c);
    for (int ch = 0; ch < c; ++ch)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) img.plane(ch)[size_t(y) * w + x] = f(x, y, ch);
    return img;
}

double psnr(const gtri::Image& a, const gtri::Image& b);  // peak 1
// A file of testimages/ (up to 64 KiB; empty if missing).
std::vector<uint8_t> read_testimage(const char* name);
// A 64 x 64 grey file kept from an earlier encoder and that decoder's 8-bit
// output (testimages/): today's decoder gives the same pixels, version
// `version`, with sharp edges unless `with_sharp_edges` is false (and line
// edges in version 5). Asserts.
void expect_decodes_as_recorded(const char* gtri_name, const char* pgm_name, int version,
                                bool with_sharp_edges = true);
// The attributes the golden pic5 crops were written with (v8 and v10): an
// Artist, XResolution 72, ResolutionUnit inch, a matrix, and oiiotool's own
// Software and Exif:ImageHistory, every one back exactly.
void expect_golden_metadata(const std::vector<gtri::MetaItem>& metadata);
// Loads testimages/`name` as planar float, all channels (OIIO's reader).
bool load_test_image(const std::string& name, gtri::Image& img);
// PSNR of `decoded` as an 8-bit reader gets it (clamped to [0, 1] and
// rounded, as the plugin rounds) against `ref`.
double psnr_8bit(const gtri::Image& decoded, const gtri::Image& ref);

gtri::Image disc_image(int w, int h);      // a bright disc with a smooth background
// The w x h window of `src` from (x0, y0), every channel.
gtri::Image crop(const gtri::Image& src, int x0, int y0, int w, int h);
gtri::Image oblique_edge_image(int w, int h, double angle_deg, double offset = 0.0);

// The same triangles stored differently: shuffled, each rotated by a random
// number of corners, adjacency rebuilt. Any stage of the decoder given this
// instead of `m` must produce the same result (CGAL's storage order is not
// part of the format).
gtri::TriMesh storage_shuffled(const gtri::TriMesh& m, std::mt19937& rng);

// The Delaunay triangulation of the four corners and n - 4 distinct random
// pixels of a w x h image, in canonical (Morton) order.
gtri::TriMesh random_delaunay_mesh(int w, int h, int n, unsigned seed);

}  // namespace gtri_test
