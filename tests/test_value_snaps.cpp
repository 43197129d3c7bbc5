// Snapped quantiser levels (format version 6): their values, their coding,
// and what they buy on flat colours.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "format/container.h"
#include "format/payload.h"
#include "enc/quantizer.h"
#include "test_util.h"
#include "format/value_snaps.h"

using namespace gtri;

TEST(ValueSnaps, LevelsStayInOrderAndNearestLevelIsTheNearest) {
    const double step = 0.03;
    const Snaps snaps = {{-2, 127}, {-1, -128}, {0, 40}, {3, -90}, {4, 100}, {9, 1}};
    // Every level decodes inside its own cell, so the levels stay in order.
    for (int32_t q = -6; q < 14; ++q) {
        const double v = snapped_value(snaps, step, q);
        EXPECT_GE(v, (q - 0.5) * step - 1e-12) << q;
        EXPECT_LT(v, (q + 0.5) * step) << q;
        EXPECT_LT(snapped_value(snaps, step, q - 1), v) << q;
    }
    EXPECT_EQ(snapped_value(snaps, step, 3), (3.0 - 90.0 / 256.0) * step);
    EXPECT_EQ(snapped_value(snaps, step, 5), 5.0 * step);  // not snapped: the plain lattice
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> x(-0.2, 0.35);
    for (int i = 0; i < 2000; ++i) {
        const double v = x(rng);
        int32_t best = -100;
        for (int32_t q = -12; q < 20; ++q)
            if (best == -100 || std::fabs(snapped_value(snaps, step, q) - v) < std::fabs(snapped_value(snaps, step, best) - v))
                best = q;
        EXPECT_EQ(nearest_level(snaps, step, v), best) << v;
    }
}

TEST(ValueSnaps, FlatColoursAreFoundAndSnappedWithinTheLevelsSpacing) {
    // Two flat halves and a noisy strip: only the halves are flat colours.
    const int w = 64, h = 48;
    std::mt19937 rng(5);
    gtri::Image img = gtri_test::make_image(w, h, 1, [&](int x, int, int) {
        return x < 28 ? 0.3137f : x < 36 ? float(rng() % 256) / 255.0f : 0.7098f;
    });
    const std::vector<FrequentValue> f = frequent_values(img.plane(0), w, h, 16, 64);
    ASSERT_EQ(f.size(), 2u);
    EXPECT_EQ(f[0].value, double(0.3137f));  // the wider half first
    EXPECT_EQ(f[1].value, double(0.7098f));
    const double step = 0.1;
    // Fitted values: most on the two colours, a few blended between them.
    std::vector<double> fit(40, 0.3137), weight(60, 5.0);
    fit.resize(55, 0.7098);
    fit.resize(60, 0.52);
    const Snaps s = choose_snaps(f, step, fit, weight, 1e-6);
    ASSERT_EQ(s.size(), 2u);
    for (const FrequentValue& v : f) {
        const int32_t q = nearest_level(s, step, v.value);
        EXPECT_LT(std::fabs(snapped_value(s, step, q) - v.value), step / 512 + 1e-12);
    }
    // Too dear, or no fitted value near the colours: nothing snaps.
    EXPECT_TRUE(choose_snaps(f, step, fit, weight, 1e6).empty());
    EXPECT_TRUE(choose_snaps(f, step, std::vector<double>(60, 0.52), weight, 1e-6).empty());
    // Two colours in neighbouring cells that would leave levels closer than
    // half a step: the second one does not snap its level.
    const std::vector<FrequentValue> close = {{0.144, 500}, {0.156, 400}};
    const Snaps c = choose_snaps(close, step, std::vector<double>{0.144, 0.156}, std::vector<double>{1, 1}, 1e-6);
    ASSERT_EQ(c.size(), 1u);
    EXPECT_EQ(c[0].q, 1);
}

TEST(ValueSnaps, QuantiserPicksSnappedLevelsAndSurvivesThePayload) {
    const int w = 60, h = 40;
    TriMesh dt = gtri_test::random_delaunay_mesh(w, h, 90, 7);
    ASSERT_FALSE(dt.tris.empty());
    const uint8_t step_index = 176;
    const double step = step_from_index(step_index);  // 1/32
    const Snaps snaps = {{2, 77}, {5, -30}, {6, 120}};
    // Fits at exactly the snapped values are quantised onto them (no
    // distortion term pulls elsewhere without a Gram matrix).
    std::vector<double> fit;
    for (size_t i = 0; i < dt.vertices.size(); ++i) fit.push_back(snapped_value(snaps, step, int32_t(2 + i % 5)));
    const std::vector<int32_t> q = quantize_coefficients(Eigen::SparseMatrix<double>(), VertexGraph(), fit, step, 0.0, &snaps);
    for (size_t i = 0; i < fit.size(); ++i) EXPECT_EQ(q[i], int32_t(2 + i % 5)) << i;

    Payload p;
    p.grid_w = w;
    p.grid_h = h;
    p.vertices = dt.vertices;
    p.boundary_vertices = uint32_t(dt.boundary_vertex_count());
    p.step_index = {step_index, 150};
    p.snaps = {snaps, {{-3, -5}}};
    p.values = {q, std::vector<int32_t>(q.size(), -3)};
    std::vector<uint8_t> bytes;
    TriMesh work = dt;
    ASSERT_TRUE(write_payload(p, kVersion, work, bytes));
    Payload r;
    TriMesh mesh;
    Status s = read_payload(bytes.data(), bytes.size(), kVersion, w, h, 2, r, mesh);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(r.snaps, p.snaps);
    EXPECT_EQ(r.values, p.values);
    // Every vertex pixel shows its snapped level.
    const std::vector<float> planes = render_payload(mesh, r);
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
        const size_t px = size_t(mesh.vertices[v][1]) * w + size_t(mesh.vertices[v][0]);
        // (The rebuilt mesh is in the same canonical order as p.vertices.)
        EXPECT_EQ(planes[px], float(payload_value(r, 0, r.values[0][v])));
        EXPECT_EQ(planes[size_t(w) * h + px], float(payload_value(r, 1, -3)));
    }
    EXPECT_EQ(payload_value(r, 1, -3), (-3.0 - 5.0 / 256.0) * step_from_index(150));
    // Version 5 cannot carry snaps; levels out of order are not written.
    std::vector<uint8_t> v5;
    work = dt;
    EXPECT_FALSE(write_payload(p, 5, work, v5));
    Payload bad = p;
    bad.snaps[0] = {{5, 0}, {5, 3}};
    work = dt;
    EXPECT_FALSE(write_payload(bad, kVersion, work, v5));
}

TEST(ValueSnaps, CorruptSnapListsAreRejected) {
    const int w = 40, h = 30;
    TriMesh dt = gtri_test::random_delaunay_mesh(w, h, 30, 2);
    Payload p;
    p.grid_w = w;
    p.grid_h = h;
    p.vertices = dt.vertices;
    p.boundary_vertices = uint32_t(dt.boundary_vertex_count());
    p.step_index = {140};
    p.snaps = {{{1, 10}, {4, -10}}};
    p.values = {std::vector<int32_t>(dt.vertices.size(), 1)};
    std::vector<uint8_t> bytes;
    TriMesh work = dt;
    ASSERT_TRUE(write_payload(p, kVersion, work, bytes));
    // The prefix: V, K, B (one byte each here), the step byte, then the snap
    // count at byte 4.
    ASSERT_EQ(bytes[4], 2);
    Payload r;
    TriMesh mesh;
    auto read = [&](const std::vector<uint8_t>& b) { return read_payload(b.data(), b.size(), kVersion, w, h, 1, r, mesh); };
    ASSERT_TRUE(read(bytes));
    std::vector<uint8_t> many = bytes;
    many[4] = 0x81;  // varint 0x81 0x80 0x01 = 16385 snaps: over the limit
    many.insert(many.begin() + 5, {0x80, 0x01});
    Status s = read(many);
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("snapped levels"), std::string::npos) << s.message;
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + 7);  // inside the second snap
    EXPECT_FALSE(read(cut));
}

TEST(ValueSnaps, FlatColoursDecodeToTheirValueAtALowRate) {
    // Three flat colours off any coarse lattice, split by oblique lines.
    const int w = 160, h = 120;
    const float colours[3] = {83.0f / 255, 171.0f / 255, 38.0f / 255};
    gtri::Image img = gtri_test::make_image(w, h, 1, [&](int x, int y, int) {
        return colours[(2 * x + y < 200) ? 0 : (x - 2 * y > 20 ? 1 : 2)];
    });
    gtri::EncodeInput in;
    in.image = &img;
    gtri::EncodeParams on;
    on.target_bpp = 0.1;
    on.threads = 1;
    // The adaptive mesh with sharp edges alone (the regions' values are
    // their own): auto's structure candidate draws these regions exactly
    // with or without snaps.
    on.mesh = gtri::MeshMode::Adaptive;
    gtri::EncodeParams off = on;
    off.snaps = false;
    std::vector<uint8_t> file_on, file_off;
    ASSERT_TRUE(gtri::encode(in, on, file_on));
    ASSERT_TRUE(gtri::encode(in, off, file_off));
    gtri::Image dec_on, dec_off;
    gtri::FileInfo info;
    ASSERT_TRUE(gtri::decode(file_on.data(), file_on.size(), dec_on, info));
    EXPECT_GE(info.version, 6);  // (snaps from version 6 on)
    ASSERT_TRUE(gtri::decode(file_off.data(), file_off.size(), dec_off, info));
    // Pixels deep inside each region (5 px from every boundary and the
    // border) read back as their colour in 8 bits with snaps (measured: all
    // 13 881 of them, against 12 134 without; 60.4 against 52.6 dB).
    size_t inside = 0, exact_on = 0, exact_off = 0;
    for (int y = 5; y < h - 5; ++y)
        for (int x = 5; x < w - 5; ++x) {
            const float v = img.plane(0)[size_t(y) * w + x];
            bool deep = true;
            for (int dy = -5; dy <= 5 && deep; ++dy)
                for (int dx = -5; dx <= 5 && deep; ++dx) deep = img.plane(0)[size_t(y + dy) * w + x + dx] == v;
            if (!deep) continue;
            ++inside;
            auto byte = [](float f) { return std::lround(std::clamp(f, 0.0f, 1.0f) * 255.0f); };
            exact_on += byte(dec_on.plane(0)[size_t(y) * w + x]) == byte(v);
            exact_off += byte(dec_off.plane(0)[size_t(y) * w + x]) == byte(v);
        }
    ASSERT_GT(inside, size_t(w * h / 2));
    EXPECT_GT(double(exact_on), 0.95 * double(inside)) << exact_on << " of " << inside << " (off: " << exact_off << ")";
    EXPECT_GT(gtri_test::psnr_8bit(dec_on, img), gtri_test::psnr_8bit(dec_off, img));
}
