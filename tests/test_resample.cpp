// Reads at another size (render_resampled): the box-filtered levels equal
// the decode filtered pixel by pixel, the area renderer matches an exact
// (brute-force) area computation, and sharp edges stay sharp when enlarged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>

#include "common/area_raster.h"
#include "common/drawing_enlarge.h"
#include "common/plane_resample.h"
#include "common/delaunay.h"
#include "common/raster.h"
#include "gtri/codec.h"
#include "test_util.h"

using namespace gtri;
using namespace gtri_test;

namespace {

// The w x h image box-filtered to ow x oh (ow <= w, oh <= h) as OIIO's
// box filter does it: each output pixel the mean of the source pixels whose
// centres lie in its closed footprint.
Image box_filtered(const Image& in, int ow, int oh) {
    Image out;
    out.resize(ow, oh, in.channels);
    const double fx = double(in.width) / ow, fy = double(in.height) / oh;
    for (int c = 0; c < in.channels; ++c)
        for (int j = 0; j < oh; ++j)
            for (int i = 0; i < ow; ++i) {
                double sum = 0;
                int count = 0;
                for (int y = 0; y < in.height; ++y) {
                    if (y + 0.5 < j * fy - 1e-9 || y + 0.5 > (j + 1) * fy + 1e-9) continue;
                    for (int x = 0; x < in.width; ++x) {
                        if (x + 0.5 < i * fx - 1e-9 || x + 0.5 > (i + 1) * fx + 1e-9) continue;
                        sum += in.plane(c)[size_t(y) * in.width + x];
                        ++count;
                    }
                }
                out.plane(c)[size_t(j) * ow + i] = float(sum / count);
            }
    return out;
}

double max_difference(const Image& a, const Image& b) {
    EXPECT_EQ(a.data.size(), b.data.size());
    double d = 0;
    for (size_t k = 0; k < std::min(a.data.size(), b.data.size()); ++k)
        d = std::max(d, double(std::fabs(a.data[k] - b.data[k])));
    return d;
}

std::vector<uint8_t> encoded(const Image& img, double bpp) {
    EncodeInput in;
    in.image = &img;
    EncodeParams params;
    params.target_bpp = bpp;
    params.effort = 1;
    std::vector<uint8_t> file;
    EXPECT_TRUE(encode(in, params, file));
    return file;
}

// Every smaller size of a file: the decode box-filtered. The golden files
// cover the sharp edges, anti-aliased pixels with moved vertices (version
// 9), painted lines (versions 5 to 8) and a spatial texture layer (version
// 14, whose contexts are the mesh's decode); the encoded ones colour (YCoCg)
// and a one-pixel-wide image (padded in the file).
void expect_levels_are_the_filtered_decode(const std::vector<uint8_t>& file) {
    ASSERT_FALSE(file.empty());
    Image full;
    FileInfo info;
    ASSERT_TRUE(decode(file.data(), file.size(), full, info));
    ParsedFilePtr parsed;
    ASSERT_TRUE(parse(file.data(), file.size(), parsed));
    const int w = full.width, h = full.height;
    for (auto [ow, oh] : std::vector<std::pair<int, int>>{
             {w, h}, {(w + 1) / 2, (h + 1) / 2}, {(w + 3) / 4, (h + 3) / 4}, {std::max(1, w / 3), std::max(1, h - 1)},
             {std::max(1, 2 * w / 5), std::max(1, 2 * h / 5)},  // (90 x 70 -> 36 x 28: centres on boundaries)
             {std::max(1, w - 7), std::max(1, h / 5)}, {1, 1}}) {
        Image level;
        ASSERT_TRUE(render_resampled(*parsed, ow, oh, level)) << ow << "x" << oh;
        ASSERT_EQ(level.width, ow);
        ASSERT_EQ(level.height, oh);
        EXPECT_LT(max_difference(level, box_filtered(full, ow, oh)), 2e-5) << w << "x" << h << " -> " << ow << "x" << oh;
    }
}

}  // namespace

TEST(Resample, SmallerReadsAreTheDecodeBoxFiltered) {
    // (v11_hdr32 and v17_hdr32: HDR colour through the log and the PQ
    // transfer, averaged as the values read, not as the transfer's.)
    for (const char* name : {"v14_pic5crop64.gtri", "v9_drawing64.gtri", "v8_pic5crop64.gtri", "v5_pic5crop64.gtri",
                             "v2_phantom64.gtri", "v11_hdr32.gtri", "v17_hdr32.gtri"}) {
        SCOPED_TRACE(name);
        expect_levels_are_the_filtered_decode(read_testimage(name));
    }
    SCOPED_TRACE("colour disc");
    const Image disc = disc_image(90, 70);
    Image colour = make_image(90, 70, 3, [&](int x, int y, int c) {
        return disc.plane(0)[size_t(y) * 90 + x] * (0.4f + 0.3f * c);
    });
    expect_levels_are_the_filtered_decode(encoded(colour, 1.5));
    SCOPED_TRACE("one column");
    expect_levels_are_the_filtered_decode(encoded(make_image(1, 40, 1, [](int, int y, int) { return y < 20 ? 0.2f : 0.9f; }), 8));
}

TEST(Resample, TheSamePixelsOnAnyThreadCount) {
    const std::vector<uint8_t> file = read_testimage("v9_drawing64.gtri");
    ASSERT_FALSE(file.empty());
    ParsedFilePtr parsed;
    ASSERT_TRUE(parse(file.data(), file.size(), parsed));
    for (auto [ow, oh] : std::vector<std::pair<int, int>>{{32, 32}, {200, 150}}) {
        Image one, many;
        ASSERT_TRUE(render_resampled(*parsed, ow, oh, one, nullptr, 1));
        ASSERT_TRUE(render_resampled(*parsed, ow, oh, many, nullptr, 7));
        EXPECT_EQ(one.data, many.data) << ow << "x" << oh;
    }
}

TEST(Resample, SizesOutOfRangeAreErrors) {
    const std::vector<uint8_t> file = read_testimage("v9_drawing64.gtri");
    ParsedFilePtr parsed;
    ASSERT_TRUE(parse(file.data(), file.size(), parsed));
    Image out;
    for (auto [ow, oh] : std::vector<std::pair<int, int>>{{0, 10}, {10, -1}, {70000, 10}}) {
        const Status s = render_resampled(*parsed, ow, oh, out);
        EXPECT_FALSE(s);
        EXPECT_NE(s.message.find("1 to 65535"), std::string::npos) << s.message;
    }
}

// The integral of a linear function over a triangle cut by a box, against
// a fine grid of samples of the same.
TEST(Resample, ClippedTriangleIntegralIsExact) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> coord(-1.0, 4.0), val(-1.0, 1.0);
    for (int trial = 0; trial < 30; ++trial) {
        double u[3], v[3], f[3];
        for (int k = 0; k < 3; ++k) {
            u[k] = coord(rng);
            v[k] = coord(rng);
            f[k] = val(rng);
        }
        const double u0 = 0.5, u1 = 2.25, v0 = 0.75, v1 = 3.0;
        double area = 0, integral = 0;
        clipped_triangle_integral(u, v, f, u0, u1, v0, v1, area, integral);
        const double d = (u[1] - u[0]) * (v[2] - v[0]) - (u[2] - u[0]) * (v[1] - v[0]);
        const int n = 1000;
        double a = 0, s = 0;
        const double du = (u1 - u0) / n, dv = (v1 - v0) / n;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double x = u0 + (i + 0.5) * du, y = v0 + (j + 0.5) * dv;
                const double b1 = ((x - u[0]) * (v[2] - v[0]) - (u[2] - u[0]) * (y - v[0])) / d;
                const double b2 = ((u[1] - u[0]) * (y - v[0]) - (x - u[0]) * (v[1] - v[0])) / d;
                const double b0 = 1 - b1 - b2;
                if (b0 < 0 || b1 < 0 || b2 < 0) continue;
                a += du * dv;
                s += du * dv * (b0 * f[0] + b1 * f[1] + b2 * f[2]);
            }
        EXPECT_NEAR(area, a, 0.01) << trial;
        EXPECT_NEAR(integral, s, 0.01) << trial;
    }
}

// The accumulator over a whole mesh of constant triangles (every edge a
// jump) against the exact area of each triangle in each output pixel.
TEST(Resample, AreaRenderingMatchesExactAreas) {
    const int w = 40, h = 30;
    const TriMesh m = random_delaunay_mesh(w, h, 60, 11);
    std::vector<std::array<int32_t, 3>> corner(m.tris.size());
    std::vector<float> value(m.tris.size() * 3);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> val(0.0f, 1.0f);
    for (size_t t = 0; t < m.tris.size(); ++t) {
        const float v = val(rng);
        for (int k = 0; k < 3; ++k) {
            corner[t][size_t(k)] = int32_t(3 * t + size_t(k));
            value[3 * t + size_t(k)] = v + 0.05f * float(k);  // linear inside, jumps across edges
        }
    }
    for (auto [ow, oh] : std::vector<std::pair<int, int>>{{97, 61}, {160, 120}, {13, 9}}) {
        std::vector<float> plane(size_t(ow) * size_t(oh));
        AreaAccumulator acc({w, h, ow, oh, 1}, 1, plane.data());
        acc.add_mesh(m, corner, {value.data()}, 2);
        acc.finish();
        const double kx = double(ow) / w, ky = double(oh) / h;
        for (int j = 0; j < oh; ++j)
            for (int i = 0; i < ow; ++i) {
                // The footprint cut to the mesh's rectangle (pixel centres), in output units.
                const double u0 = std::max(double(i), 0.5 * kx), u1 = std::min(double(i + 1), (w - 0.5) * kx);
                const double v0 = std::max(double(j), 0.5 * ky), v1 = std::min(double(j + 1), (h - 0.5) * ky);
                if (u1 - u0 < 0.05 || v1 - v0 < 0.05) continue;  // (border pixels filled from neighbours)
                double area = 0, integral = 0;
                for (size_t t = 0; t < m.tris.size(); ++t) {
                    double u[3], v[3], f[3];
                    for (int k = 0; k < 3; ++k) {
                        u[k] = (m.vertices[size_t(m.tris[t][size_t(k)])][0] + 0.5) * kx;
                        v[k] = (m.vertices[size_t(m.tris[t][size_t(k)])][1] + 0.5) * ky;
                        f[k] = value[size_t(corner[t][size_t(k)])];
                    }
                    double a = 0, s = 0;
                    clipped_triangle_integral(u, v, f, u0, u1, v0, v1, a, s);
                    area += a;
                    integral += s;
                }
                ASSERT_NEAR(area, (u1 - u0) * (v1 - v0), 1e-9);
                EXPECT_NEAR(plane[size_t(j) * ow + i], integral / area, 1e-5) << i << "," << j << " at " << ow << "x" << oh;
            }
    }
}

// A jump across a mesh edge read at 4x: every row goes from one side's
// value to the other's through the one or two pixels the edge crosses (an
// interpolated raster spreads it over several).
TEST(Resample, SharpEdgesStaySharpWhenEnlarged) {
    const int w = 48, h = 32;
    for (int top : {20, 23}) {
        const std::vector<Point> pts = {{0, 0}, {top, 0}, {w - 1, 0}, {0, h - 1}, {20, h - 1}, {w - 1, h - 1}};
        TriMesh m;
        ASSERT_TRUE(delaunay_triangulate(pts, m));
        std::vector<std::array<int32_t, 3>> corner(m.tris.size());
        std::vector<float> value(m.tris.size() * 3);
        for (size_t t = 0; t < m.tris.size(); ++t) {
            double cx = 0;
            for (int k = 0; k < 3; ++k) cx += m.vertices[size_t(m.tris[t][size_t(k)])][0] / 3.0;
            // Left of the line from (top, 0) to (20, h - 1): 0.15, right: 0.85.
            const double x_line = top + (20.0 - top) * 0.5;
            for (int k = 0; k < 3; ++k) {
                corner[t][size_t(k)] = int32_t(3 * t + size_t(k));
                value[3 * t + size_t(k)] = cx < x_line ? 0.15f : 0.85f;
            }
        }
        const int ow = 4 * w, oh = 4 * h;
        std::vector<float> plane(size_t(ow) * size_t(oh));
        AreaAccumulator acc({w, h, ow, oh, 1}, 1, plane.data());
        acc.add_mesh(m, corner, {value.data()}, 1);
        acc.finish();
        for (int y = 0; y < oh; ++y) {
            int mixed = 0, dark = 0, bright = 0;
            for (int x = 0; x < ow; ++x) {
                const float v = plane[size_t(y) * ow + x];
                if (std::fabs(v - 0.15f) < 1e-4f) ++dark;
                else if (std::fabs(v - 0.85f) < 1e-4f) ++bright;
                else ++mixed;
            }
            // (The oblique edge crosses a column boundary within some rows.)
            EXPECT_LE(mixed, top == 20 ? 1 : 2) << "row " << y << " of the edge from x = " << top;
            EXPECT_GT(dark, 70);
            EXPECT_GT(bright, 90);
        }
    }
}

namespace {

// Two colours split by a circle's edge and a slanted line, each pixel of
// scale·w x scale·h the exact mix of its area on either side (sampled
// 12 x 12 per pixel): the same picture at 1x and at 4x, as a renderer draws
// an anti-aliased drawing.
Image two_colour_drawing(int w, int h, int scale) {
    const int s = 12;
    return make_image(w * scale, h * scale, 3, [&](int x, int y, int c) {
        const float inside[3] = {0.9f, 0.2f, 0.1f}, outside[3] = {0.1f, 0.3f, 0.8f};
        int in = 0;
        for (int j = 0; j < s; ++j)
            for (int i = 0; i < s; ++i) {
                const double u = (x + (i + 0.5) / s) / scale, v = (y + (j + 0.5) / s) / scale;
                const bool disc = (u - 0.45 * w) * (u - 0.45 * w) + (v - 0.5 * h) * (v - 0.5 * h) < 0.09 * w * w;
                in += disc || u + 0.37 * v > 0.8 * w;
            }
        const float cover = float(in) / (s * s);
        return cover * inside[c] + (1 - cover) * outside[c];
    });
}

Image enlarged(const Image& src, int ow, int oh, bool drawing) {
    Image out;
    out.resize(ow, oh, src.channels);
    if (drawing)
        enlarge_drawing(src.data.data(), src.width, src.height, src.channels, ow, oh, out.data.data());
    else
        add_resampled(src.data.data(), src.width, src.height, src.channels, ow, oh, out.data.data());
    return out;
}

}  // namespace

// An anti-aliased drawing enlarged 4x: its edges steepened come closer to
// the true 4x rendering than bilinear interpolation, every value stays in
// its neighbourhood's range, and box-filtered back the 1x image is kept.
TEST(DrawingEnlarge, AntiAliasedEdgesComeCloserToTheTrueRendering) {
    const int w = 40, h = 30;
    const Image small = two_colour_drawing(w, h, 1), truth = two_colour_drawing(w, h, 4);
    const Image sharp = enlarged(small, 4 * w, 4 * h, true), smooth = enlarged(small, 4 * w, 4 * h, false);
    const double gain = psnr(sharp, truth) - psnr(smooth, truth);
    EXPECT_GT(gain, 0.8) << psnr(sharp, truth) << " against bilinear " << psnr(smooth, truth);
    for (int c = 0; c < 3; ++c) {
        const auto [lo, hi] = std::minmax_element(small.plane(c), small.plane(c) + w * h);
        for (size_t i = 0; i < size_t(16 * w * h); ++i) {
            EXPECT_GE(sharp.plane(c)[i], *lo);
            EXPECT_LE(sharp.plane(c)[i], *hi);
        }
    }
    double error = 0;
    const Image back = box_filtered(sharp, w, h);
    for (size_t i = 0; i < back.data.size(); ++i) error += std::fabs(back.data[i] - small.data[i]);
    EXPECT_LT(error / double(back.data.size()), 0.01);
}

// What is not an anti-aliased step stays bilinear: a smooth ramp, a flat
// image, and a one-pixel line (both its sides one colour).
TEST(DrawingEnlarge, WhatIsNotAStepStaysBilinear) {
    const Image ramp = make_image(30, 20, 2, [](int x, int y, int c) { return 0.02f * x + 0.01f * y + 0.1f * c; });
    const Image flat = make_image(9, 7, 1, [](int, int, int) { return 0.4f; });
    const Image line = make_image(24, 16, 1, [](int x, int, int) { return x == 11 ? 0.9f : 0.1f; });
    for (const Image* img : {&ramp, &flat, &line})
        for (auto [ow, oh] : std::vector<std::pair<int, int>>{{img->width * 4, img->height * 4},
                                                              {img->width * 3 / 2, img->height},
                                                              {img->width + 1, img->height / 2}})
            EXPECT_EQ(enlarged(*img, ow, oh, true).data, enlarged(*img, ow, oh, false).data)
                << img->width << "x" << img->height << " -> " << ow << "x" << oh;
}

// A palette file read larger is its exact image enlarged as a drawing.
TEST(DrawingEnlarge, PaletteFilesReadLargerAsDrawings) {
    // (Coverage in sixteenths: few enough colours for the palette layer.)
    Image img = two_colour_drawing(40, 30, 1);
    for (float& v : img.data) v = std::round(v * 16) / 16;
    EncodeInput in;
    in.image = &img;
    EncodeParams params;
    std::vector<uint8_t> file;
    ASSERT_TRUE(encode(in, params, file));
    Image exact;
    FileInfo info;
    ASSERT_TRUE(decode(file.data(), file.size(), exact, info));
    ASSERT_GT(info.palette_bytes, 0u);
    ASSERT_EQ(exact.data, img.data);
    ParsedFilePtr parsed;
    ASSERT_TRUE(parse(file.data(), file.size(), parsed));
    for (auto [ow, oh] : std::vector<std::pair<int, int>>{{160, 120}, {61, 30}, {50, 20}}) {
        Image read;
        ASSERT_TRUE(render_resampled(*parsed, ow, oh, read));
        EXPECT_EQ(read.data, enlarged(img, ow, oh, true).data) << ow << "x" << oh;
    }
}
