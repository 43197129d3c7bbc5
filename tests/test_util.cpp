#include "test_util.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <OpenImageIO/imageio.h>

#include "common/delaunay.h"
#include "format/position_coder.h"

namespace gtri_test {

double psnr(const gtri::Image& a, const gtri::Image& b) {
    double se = 0;
    for (size_t i = 0; i < a.data.size(); ++i) {
        double d = double(a.data[i]) - double(b.data[i]);
        se += d * d;
    }
    double mse = se / double(a.data.size());
    return mse > 0 ? 10 * std::log10(1.0 / mse) : 99.0;
}

bool load_test_image(const std::string& name, gtri::Image& img) {
    auto in = OIIO::ImageInput::open(std::string(GTRI_TESTIMAGES) + "/" + name);
    if (!in) return false;
    const OIIO::ImageSpec& s = in->spec();
    std::vector<float> px(size_t(s.width) * s.height * s.nchannels);
    if (!in->read_image(0, 0, 0, -1, OIIO::TypeDesc::FLOAT, px.data())) return false;
    img.resize(s.width, s.height, s.nchannels);
    for (size_t i = 0; i < size_t(s.width) * s.height; ++i)
        for (int c = 0; c < s.nchannels; ++c) img.plane(c)[i] = px[i * size_t(s.nchannels) + size_t(c)];
    return true;
}

double psnr_8bit(const gtri::Image& decoded, const gtri::Image& ref) {
    gtri::Image q = decoded;
    for (float& v : q.data) v = float(std::lround(std::min(1.0f, std::max(0.0f, v)) * 255.0f)) / 255.0f;
    return psnr(q, ref);
}

gtri::Image crop(const gtri::Image& src, int x0, int y0, int w, int h) {
    gtri::Image out;
    out.resize(w, h, src.channels);
    for (int c = 0; c < src.channels; ++c)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                out.plane(c)[size_t(y) * w + size_t(x)] = src.plane(c)[size_t(y0 + y) * src.width + size_t(x0 + x)];
    return out;
}

gtri::Image disc_image(int w, int h) {
    return make_image(w, h, 1, [&](int x, int y, int) {
        double dx = x - w * 0.45, dy = y - h * 0.55;
        double r = std::sqrt(dx * dx + dy * dy);
        double bg = 0.2 + 0.1 * x / double(w);
        return float(r < 0.3 * std::min(w, h) ? 0.85 : bg);
    });
}

gtri::Image oblique_edge_image(int w, int h, double angle_deg, double offset) {
    const double a = angle_deg * M_PI / 180.0;
    const double nx = -std::sin(a), ny = std::cos(a);
    return make_image(w, h, 1, [&](int x, int y, int) {
        double s = (x - w / 2.0) * nx + (y - h / 2.0) * ny - offset;
        return float(s > 0 ? 0.8 : 0.2);
    });
}

gtri::TriMesh storage_shuffled(const gtri::TriMesh& m, std::mt19937& rng) {
    gtri::TriMesh out;
    out.vertices = m.vertices;
    out.tris = m.tris;
    std::shuffle(out.tris.begin(), out.tris.end(), rng);
    for (auto& t : out.tris) std::rotate(t.begin(), t.begin() + rng() % 3, t.end());
    if (!out.build_adjacency()) out.tris.clear();
    return out;
}

gtri::TriMesh random_delaunay_mesh(int w, int h, int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<gtri::Point> pts = {{0, 0}, {w - 1, 0}, {0, h - 1}, {w - 1, h - 1}};
    while (int(pts.size()) < n) {
        gtri::Point p{int(rng() % unsigned(w)), int(rng() % unsigned(h))};
        if (std::find(pts.begin(), pts.end(), p) == pts.end()) pts.push_back(p);
    }
    std::sort(pts.begin(), pts.end(),
              [](const gtri::Point& a, const gtri::Point& b) { return gtri::morton_key(a) < gtri::morton_key(b); });
    gtri::TriMesh m;
    if (!gtri::delaunay_triangulate(pts, m)) m = gtri::TriMesh();
    return m;
}

std::vector<uint8_t> read_testimage(const char* name) {
    std::vector<uint8_t> bytes;
    FILE* f = std::fopen((std::string(GTRI_TESTIMAGES "/") + name).c_str(), "rb");
    if (!f) return bytes;
    bytes.resize(1 << 16);
    bytes.resize(std::fread(bytes.data(), 1, bytes.size(), f));
    std::fclose(f);
    return bytes;
}

// A file kept from an earlier encoder and that decoder's 8-bit output: the
// decoder of today must give the same pixels.
void expect_decodes_as_recorded(const char* gtri_name, const char* pgm_name, int version, bool with_sharp_edges) {
    using namespace gtri;
    const std::vector<uint8_t> file = read_testimage(gtri_name);
    const std::vector<uint8_t> pgm = read_testimage(pgm_name);
    ASSERT_FALSE(file.empty());
    const std::string header = "P5\n64 64\n255\n";
    ASSERT_EQ(pgm.size(), header.size() + 64 * 64);
    ASSERT_EQ(std::string(pgm.begin(), pgm.begin() + long(header.size())), header);
    Image out;
    FileInfo info;
    Mesh mesh;
    Status s = decode(file.data(), file.size(), out, info, &mesh);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(info.version, version);
    EXPECT_EQ(mesh.sharp_edges.empty(), !with_sharp_edges);
    if (version == 5) {
        EXPECT_FALSE(mesh.line_edges.empty());
    }
    ASSERT_EQ(out.width, 64);
    ASSERT_EQ(out.height, 64);
    ASSERT_EQ(out.channels, 1);
    // The same pixels up to the 8-bit conversion's rounding of halves.
    int differ = 0;
    for (size_t i = 0; i < out.data.size(); ++i) {
        const double v = std::clamp(double(out.data[i]), 0.0, 1.0) * 255.0;
        const double d = std::fabs(v - double(pgm[header.size() + i]));
        EXPECT_LT(d, 0.75) << "pixel " << i;
        differ += d > 0.5;
    }
    EXPECT_LE(differ, 4) << "the recorded decoder's pixels";
}

}  // namespace gtri_test

void gtri_test::expect_golden_metadata(const std::vector<gtri::MetaItem>& metadata) {
    using gtri::MetaItem;
    auto item = [&](const std::string& name) -> const MetaItem* {
        for (const MetaItem& m : metadata)
            if (m.name == name) return &m;
        return nullptr;
    };
    const MetaItem* software = item("Software");
    const MetaItem* history = item("Exif:ImageHistory");
    const MetaItem* matrix = item("worldtocamera");
    ASSERT_TRUE(software && history && matrix && item("Artist") && item("XResolution") && item("ResolutionUnit"));
    EXPECT_EQ(item("Artist")->strings, std::vector<std::string>{"gtri golden file"});
    EXPECT_EQ(item("ResolutionUnit")->strings, std::vector<std::string>{"inch"});
    EXPECT_EQ(item("XResolution")->floats, std::vector<float>{72.0f});
    ASSERT_EQ(software->strings.size(), 1u);
    ASSERT_EQ(history->strings.size(), 1u);
    EXPECT_EQ(software->strings[0], "OpenImageIO 2.4.7.1 : " + history->strings[0]);
    EXPECT_EQ(history->strings[0].rfind("oiiotool pic5.png --cut 64x64+240+180 --ch R", 0), 0u);
    EXPECT_EQ(matrix->type_hint, "matrix");
    EXPECT_EQ(matrix->floats.size(), 16u);
}
