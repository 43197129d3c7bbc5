#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "format/container.h"
#include "common/crc32.h"
#include "common/planes.h"
#include "format/payload.h"
#include "enc/encoder_testing.h"
#include "test_util.h"

using namespace gtri;

namespace {
std::vector<uint8_t> encode_ok(const Image& img, EncodeParams p, EncodeStats* st = nullptr, int alpha = -1) {
    EncodeInput in;
    in.image = &img;
    in.alpha_channel = alpha;
    std::vector<uint8_t> file;
    Status s = encode(in, p, file, st);
    EXPECT_TRUE(s) << s.message;
    return file;
}
}  // namespace

TEST(Codec, DecoderRebuildsTheEncodersTriangulation) {
    Image img = gtri_test::disc_image(96, 80);
    EncodeParams p;
    p.vertices = 300;
    EncodeStats st;
    auto file = encode_ok(img, p, &st);
    Image out;
    FileInfo info;
    Mesh mesh;
    ASSERT_TRUE(decode(file.data(), file.size(), out, info, &mesh));
    EXPECT_EQ(mesh.vertices, st.mesh.vertices);
    EXPECT_EQ(mesh.triangles, st.mesh.triangles);
    EXPECT_EQ(info.vertices, 300u);
    EXPECT_EQ(info.triangles, mesh.triangles.size());
}

TEST(Codec, LatticeMeshesKeepEveryVertexOnTheLatticeAndDecodeTheSame) {
    // 97 x 80: the last column (96) is an even one, the last row (79) is on
    // the lattice by the clamp rule only.
    Image img = gtri_test::disc_image(97, 80);
    for (MeshMode mode : {MeshMode::Adaptive, MeshMode::Geodesic}) {
        SCOPED_TRACE(mode == MeshMode::Adaptive ? "adaptive" : "geodesic");
        for (int vertices : {0, 150}) {
            EncodeParams p;
            p.mesh = mode;
            p.position_shift = 1;
            if (vertices > 0) p.vertices = vertices;
            else p.target_bpp = 0.3;
            EncodeStats st;
            auto file = encode_ok(img, p, &st);
            EXPECT_EQ(st.position_shift, 1);
            if (vertices > 0) {
                EXPECT_EQ(st.vertices, uint32_t(vertices));
            }
            size_t last_row = 0;
            for (const auto& v : st.mesh.vertices) {
                const int x = v[0], y = v[1];
                EXPECT_TRUE((x % 2 == 0 || x == 96) && (y % 2 == 0 || y == 79)) << x << "," << y;
                last_row += y == 79;
            }
            EXPECT_GE(last_row, 2u);  // the corners at least
            Image out;
            FileInfo info;
            Mesh mesh;
            ASSERT_TRUE(decode(file.data(), file.size(), out, info, &mesh));
            EXPECT_EQ(info.version, kWriteVersion);
            EXPECT_EQ(mesh.vertices, st.mesh.vertices);
            EXPECT_EQ(mesh.triangles, st.mesh.triangles);
        }
    }
}

TEST(Codec, CocircularGridImageDecodesToTheSameMesh) {
    // A constant-metric image makes FPS pick a near-lattice of points.
    Image img = gtri_test::make_image(65, 65, 1, [](int x, int y, int) { return float(((x / 8 + y / 8) % 2) * 0.5 + 0.25); });
    EncodeParams p;
    p.vertices = 81;
    p.anisotropy = 0.0;
    EncodeStats st;
    auto file = encode_ok(img, p, &st);
    Image out;
    FileInfo info;
    Mesh mesh;
    ASSERT_TRUE(decode(file.data(), file.size(), out, info, &mesh));
    EXPECT_EQ(mesh.triangles, st.mesh.triangles);
}

TEST(Codec, RateTargetIsNeverExceededAndPsnrRisesWithRate) {
    // A disc over a smooth texture: neither trivially exact nor noise.
    Image disc = gtri_test::disc_image(128, 128);
    Image img = gtri_test::make_image(128, 128, 1, [&](int x, int y, int) {
        return float(disc.plane(0)[size_t(y) * 128 + x] * 0.8 + 0.1 * std::sin(x * 0.21) * std::cos(y * 0.17));
    });
    double last = 0;
    for (double bpp : {0.1, 0.2, 0.4, 0.8}) {
        EncodeParams p;
        p.target_bpp = bpp;
        auto file = encode_ok(img, p);
        EXPECT_LE(file.size(), size_t(bpp * 128 * 128 / 8));
        Image out;
        FileInfo info;
        ASSERT_TRUE(decode(file.data(), file.size(), out, info));
        double q = gtri_test::psnr(out, img);
        EXPECT_GT(q, last) << "at " << bpp << " bpp";
        last = q;
    }
}

TEST(Codec, QualityLandsInItsPsnrWindowSoHigherQualityIsNeverWorse) {
    // Grey: the disc over a smooth texture; RGB: two colours split by an
    // oblique step over a ramp. Both rounded to 8 bits, as files are.
    Image disc = gtri_test::disc_image(96, 96);
    Image grey = gtri_test::make_image(96, 96, 1, [&](int x, int y, int) {
        float v = float(disc.plane(0)[size_t(y) * 96 + x] * 0.8 + 0.1 * std::sin(x * 0.21) * std::cos(y * 0.17) + 0.05);
        return float(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)) / 255.0f;
    });
    Image rgb = gtri_test::make_image(80, 64, 3, [](int x, int y, int c) {
        float v = (2 * x + y > 120 ? 0.7f : 0.2f) + 0.1f * float(c) + 0.003f * float(x + c * y);
        return float(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)) / 255.0f;
    });
    EXPECT_DOUBLE_EQ(quality_psnr(50), 32.5);
    EXPECT_LT(quality_psnr(99), quality_psnr(100));
    for (const Image* img : {&grey, &rgb}) {
        double last = 0;
        for (int q : {20, 35, 36, 37, 50, 51, 65}) {
            EncodeParams p;
            p.quality = q;
            auto file = encode_ok(*img, p);
            Image out;
            FileInfo info;
            ASSERT_TRUE(decode(file.data(), file.size(), out, info));
            const double db = gtri_test::psnr_8bit(out, *img);
            EXPECT_GE(db, quality_psnr(q)) << img->channels << " channels, Q " << q;
            EXPECT_LT(db, quality_psnr(q + 1)) << img->channels << " channels, Q " << q;
            EXPECT_GE(db, last) << img->channels << " channels, Q " << q;
            last = db;
        }
    }
}

TEST(Codec, ColourAndAlphaRoundTrip) {
    Image img = gtri_test::make_image(50, 40, 4, [](int x, int y, int c) {
        if (c == 3) return float(x > 25 ? 1.0 : 0.0);
        return float(0.2 + 0.15 * c + 0.01 * x * (c == 1) + 0.01 * y * (c == 2));
    });
    EncodeParams p;
    p.target_bpp = 2.0;
    auto file = encode_ok(img, p, nullptr, 3);
    Image out;
    FileInfo info;
    ASSERT_TRUE(decode(file.data(), file.size(), out, info));
    EXPECT_EQ(out.channels, 4);
    EXPECT_EQ(info.alpha_channel, 3);
    EXPECT_GT(gtri_test::psnr(out, img), 30.0);
}

TEST(Codec, TinyAndDegenerateSizes) {
    for (auto [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {1, 17}, {23, 1}, {7, 3}, {2, 2}, {300, 2}}) {
        Image img = gtri_test::make_image(w, h, 3, [](int x, int y, int c) { return float((x * 7 + y * 3 + c) % 5) / 4.0f; });
        EncodeParams p;
        p.quality = 90;
        auto file = encode_ok(img, p);
        Image out;
        FileInfo info;
        ASSERT_TRUE(decode(file.data(), file.size(), out, info)) << w << "x" << h;
        EXPECT_EQ(out.width, w);
        EXPECT_EQ(out.height, h);
    }
    Image empty;
    empty.resize(0, 5, 1);
    EncodeInput in;
    in.image = &empty;
    std::vector<uint8_t> file;
    Status s = encode(in, EncodeParams(), file);
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("zero-size"), std::string::npos);
    // Past the encoder's stated limit (2^26 pixels) a clear error, before
    // the pixels are even looked at (none are given here).
    Image huge;
    huge.width = 8192;
    huge.height = 8193;
    huge.channels = 1;
    in.image = &huge;
    s = encode(in, EncodeParams(), file);
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("at most 2^26 pixels"), std::string::npos) << s.message;
}

TEST(Codec, ConstantNoiseAndExtremeAspectImagesRoundTrip) {
    struct Case { const char* what; int w, h; std::function<float(int, int, int)> f; double min_psnr; };
    std::mt19937 rng(7);
    std::vector<float> noise(size_t(96) * 64 * 3);
    for (float& v : noise) v = float(rng() % 256) / 255.0f;
    const std::vector<Case> cases = {
        {"constant", 256, 192, [](int, int, int c) { return 0.25f + 0.25f * float(c); }, 60.0},
        // White noise cannot be compressed; the encoder must still produce a
        // valid file of the requested rate with the mean roughly right.
        {"noise", 96, 64, [&](int x, int y, int c) { return noise[(size_t(y) * 96 + x) * 3 + c]; }, 8.0},
        {"wide", 3000, 3, [](int x, int, int) { return float(x % 200) / 200.0f; }, 20.0},
        {"tall", 2, 2500, [](int, int y, int) { return y < 1200 ? 0.1f : 0.9f; }, 20.0},
    };
    for (const Case& k : cases) {
        Image img = gtri_test::make_image(k.w, k.h, 3, k.f);
        EncodeParams p;
        p.target_bpp = 1.0;
        EncodeStats st;
        std::vector<uint8_t> file = encode_ok(img, p, &st);
        EXPECT_LE(file.size() * 8, size_t(k.w) * k.h) << k.what;
        // Vertices that buy nothing are not spent: a constant image is its corners.
        if (std::string(k.what) == "constant") {
            EXPECT_LE(st.vertices, 16u);
        }
        EXPECT_GE(file.size(), min_file_bytes(uint64_t(k.w) * k.h, img.channels)) << k.what;
        Image out;
        FileInfo info;
        Status s = decode(file.data(), file.size(), out, info);
        ASSERT_TRUE(s) << k.what << ": " << s.message;
        ASSERT_EQ(out.width, k.w);
        ASSERT_EQ(out.height, k.h);
        EXPECT_GT(gtri_test::psnr(out, img), k.min_psnr) << k.what;
    }
}

TEST(Codec, OutputIsTheSameWithOneAndTwoThreads) {
    // auto runs its mesh candidates in parallel; the choice must not depend
    // on it. A rate target (the rate search) and an exact vertex count.
    auto image = [](int w, int h) {
        return gtri_test::make_image(w, h, 3, [](int x, int y, int c) {
            const double dx = x - 50.0, dy = y - 40.0;
            return float(dx * dx + dy * dy < 900.0 ? 0.8 - 0.1 * c : 0.2 + 0.004 * x);
        });
    };
    // Modes 2 and 3: one mesh, one encoder, whose per-triangle work goes on
    // the threads instead (on an image large enough for that: raster.h).
    // Modes 4 and 5: the lower efforts (one candidate; three, edges off:
    // two, the geodesic one not first). Mode 6: a low rate, where the
    // candidates on the vertex lattice join (sharing the pixel candidates'
    // seeds).
    for (int mode = 0; mode < 7; ++mode) {
        const Image img = mode < 2 || mode >= 5 ? image(120, 90) : image(200, 180);
        std::vector<uint8_t> files[3];
        for (int threads : {1, 2, 0}) {
            EncodeParams p;
            if (mode == 1) p.vertices = 150;
            else p.target_bpp = mode == 6 ? 0.1 : 0.3;
            if (mode == 2) p.mesh = MeshMode::Adaptive;
            if (mode == 3) p.mesh = MeshMode::Geodesic;
            if (mode == 4) p.effort = 1;
            if (mode == 5) {
                p.effort = 2;
                p.edges = false;
            }
            p.threads = threads;
            files[threads] = encode_ok(img, p);
        }
        EXPECT_FALSE(files[1].empty());
        EXPECT_EQ(files[1], files[2]) << "mode " << mode;
        EXPECT_EQ(files[1], files[0]) << "mode " << mode;
    }
}

TEST(Codec, EffortsKeepTheBudgetAndEffortThreeBeatsTwo) {
    // Effort 3 tries a superset of effort 2's mesh candidates and keeps the
    // best PSNR under the same budget; effort 1 (one candidate, its seeds
    // drawn at half resolution) may land anywhere, within the budget. An
    // image where they differ: a disc and an oblique step over a smooth
    // texture.
    Image img = gtri_test::make_image(160, 120, 1, [](int x, int y, int) {
        const double dx = x - 60.0, dy = y - 50.0;
        const double base = x + 0.6 * y > 150 ? 0.75 : 0.25;
        return float((dx * dx + dy * dy < 700.0 ? 0.9 : base) + 0.05 * std::sin(x * 0.13 + y * 0.07));
    });
    double last = 0.0;
    std::vector<uint8_t> files[4];
    for (int effort = 1; effort <= 3; ++effort) {
        EncodeParams p;
        p.target_bpp = 0.3;
        p.effort = effort;
        EncodeStats st;
        files[effort] = encode_ok(img, p, &st);
        EXPECT_LE(files[effort].size(), size_t(0.3 * 160 * 120 / 8));
        Image out;
        FileInfo info;
        ASSERT_TRUE(decode(files[effort].data(), files[effort].size(), out, info));
        // (The stats measure the pixels as an 8-bit reader gets them.)
        EXPECT_NEAR(gtri_test::psnr_8bit(out, img), st.psnr, 0.02) << "effort " << effort;
        if (effort == 3) {
            EXPECT_GE(st.psnr, last);
        }
        last = st.psnr;
    }
    EXPECT_NE(files[1], files[3]);  // else the test shows nothing
    // Unset (0), the effort is chosen by size: 3 up to 2^19 pixels.
    {
        EncodeParams p;
        p.target_bpp = 0.3;
        EXPECT_EQ(p.effort, 0);
        EXPECT_EQ(encode_ok(img, p), files[3]);
    }
    for (int effort : {4, -1}) {
        EncodeParams p;
        p.target_bpp = 0.3;
        p.effort = effort;
        EncodeInput in;
        in.image = &img;
        std::vector<uint8_t> file;
        const Status s = encode(in, p, file);
        EXPECT_FALSE(s) << "effort " << effort;
        EXPECT_NE(s.message.find("effort"), std::string::npos) << s.message;
    }
}

// Above 2^19 pixels the effort chosen by size is 2 (as good as 3 there at
// half the time, docs/ENCODER.md "Efforts"); at a fixed vertex count so
// that the three encodes stay quick.
TEST(Codec, EffortChosenBySizeIsTwoAboveHalfAMegapixel) {
    const int w = 1026, h = 512;  // 525312 pixels, just above 2^19
    Image img = gtri_test::make_image(w, h, 1, [](int x, int y, int) {
        const double dx = x - 380.0, dy = y - 210.0;
        const double base = x + 0.6 * y > 600 ? 0.75 : 0.25;
        return float((dx * dx + dy * dy < 11000.0 ? 0.9 : base) + 0.05 * std::sin(x * 0.03 + y * 0.02));
    });
    std::vector<uint8_t> files[4];
    for (int effort : {0, 2, 3}) {
        EncodeParams p;
        p.vertices = 300;
        p.effort = effort;
        files[effort] = encode_ok(img, p);
    }
    EXPECT_NE(files[2], files[3]);  // else the test shows nothing
    EXPECT_EQ(files[0], files[2]);
}

// The decoder renders images above 2^18 pixels on several threads; the
// pixels must not depend on how many.
TEST(Codec, DecodeIsTheSameOnOneAndManyThreads) {
    Image img = gtri_test::make_image(720, 480, 3, [](int x, int y, int c) {
        const double dx = x - 300.0, dy = y - 200.0;
        return float(dx * dx + dy * dy < 150.0 * 150.0 ? 0.7 - 0.2 * c : 0.1 + 0.001 * x + 0.0005 * c * y);
    });
    EncodeParams p;
    p.mesh = MeshMode::Adaptive;
    p.target_bpp = 0.05;
    p.threads = 1;
    std::vector<std::vector<uint8_t>> files = {encode_ok(img, p)};
    // With many vertices the triangulation runs beside the positions' decoding.
    p.target_bpp = 0;
    p.vertices = 70000;
    p.effort = 1;
    files.push_back(encode_ok(img, p));
    for (const std::vector<uint8_t>& file : files) {
        ASSERT_FALSE(file.empty());
        FileInfo info;
        Image one;
        gtri::Mesh mesh_one;
        ASSERT_TRUE(decode(file.data(), file.size(), one, info, &mesh_one, 1));
        if (&file != &files[0]) {
            ASSERT_GE(info.vertices, 65536u);  // the streaming's threshold
        }
        for (int threads : {2, 3, 0}) {
            Image many;
            gtri::Mesh mesh_many;
            ASSERT_TRUE(decode(file.data(), file.size(), many, info, &mesh_many, threads));
            ASSERT_EQ(many.data.size(), one.data.size());
            EXPECT_TRUE(many.data == one.data) << threads << " threads";
            EXPECT_EQ(mesh_many.triangles, mesh_one.triangles) << threads << " threads";
        }
    }
}

// A payload of many vertices is triangulated while its positions are
// decoded (on two threads). Damaged anywhere, truncated anywhere, it must
// read exactly as the serial decoder reads it: the same verdict, the same
// triangulation.
TEST(Codec, DamagedLargePayloadsReadAlikeOnOneAndTwoThreads) {
    Image img = gtri_test::make_image(400, 300, 1, [](int x, int y, int) {
        return float(0.5 + 0.4 * std::sin(0.11 * x) * std::cos(0.07 * y + 0.002 * x * y));
    });
    EncodeParams p;
    p.mesh = MeshMode::Adaptive;
    p.vertices = 70000;  // above the streaming's threshold
    p.effort = 1;
    const std::vector<uint8_t> file = encode_ok(img, p);
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    const std::vector<uint8_t> payload(c.payload, c.payload + c.payload_size);
    const int version = c.header.version;
    auto read_both = [&](const std::vector<uint8_t>& bytes, const std::string& what) -> bool {
        Payload p1, p2;
        TriMesh m1, m2;
        const Status s1 = read_payload(bytes.data(), bytes.size(), version, 400, 300, 1, p1, m1, nullptr, 1);
        const Status s2 = read_payload(bytes.data(), bytes.size(), version, 400, 300, 1, p2, m2, nullptr, 2);
        EXPECT_EQ(bool(s1), bool(s2)) << what << ": " << s1.message << " / " << s2.message;
        EXPECT_EQ(s1.message, s2.message) << what;
        if (s1) {
            EXPECT_EQ(m1.tris, m2.tris) << what;
        }
        return bool(s1);
    };
    ASSERT_TRUE(read_both(payload, "intact"));
    std::mt19937 rng(31);
    // The positions come first: most damage lands in them or just after.
    for (int k = 0; k < 40; ++k) {
        std::vector<uint8_t> bad = payload;
        const size_t at = 4 + rng() % std::min<size_t>(bad.size() - 4, 4000);
        bad[at] ^= uint8_t(1u << (rng() % 8));
        read_both(bad, "bit flipped at " + std::to_string(at));
    }
    for (size_t n : {size_t(20), size_t(500), size_t(2000), payload.size() / 2}) {
        std::vector<uint8_t> cut(payload.begin(), payload.begin() + std::ptrdiff_t(std::min(n, payload.size())));
        read_both(cut, "truncated to " + std::to_string(n));
    }
}

// Large images keep only a few of the rate search's fits in memory; a fit
// let go is rebuilt when asked for again. The file and the stats must be
// those of an encoder that kept them all, for every mesh mode and both
// rate and quality control.
TEST(Codec, LettingFitsGoLeavesTheFileUnchanged) {
    Image img = gtri_test::make_image(110, 84, 1, [](int x, int y, int) {
        const double dx = x - 47.0, dy = y - 38.0;
        return float(dx * dx + dy * dy < 700.0 ? 0.85 : 0.15 + 0.005 * x + 0.002 * y);
    });
    struct Case { MeshMode mode; bool edges; double bpp; int quality; };
    const Case cases[] = {{MeshMode::Adaptive, true, 0.4, -1}, {MeshMode::Adaptive, false, 0.25, -1},
                          {MeshMode::Geodesic, true, 0.3, -1}, {MeshMode::Auto, true, 0.0, 60}};
    for (const Case& c : cases) {
        EncodeParams p;
        p.mesh = c.mode;
        p.edges = c.edges;
        p.target_bpp = c.bpp;
        p.quality = c.quality;
        p.threads = 1;
        EncodeStats kept_stats, let_go_stats;
        fit_cache_limit_for_tests = 0;
        const std::vector<uint8_t> kept = encode_ok(img, p, &kept_stats);
        fit_cache_limit_for_tests = 1;
        const std::vector<uint8_t> let_go = encode_ok(img, p, &let_go_stats);
        fit_cache_limit_for_tests = 0;
        ASSERT_FALSE(kept.empty());
        EXPECT_EQ(kept, let_go) << "mode " << int(c.mode) << " bpp " << c.bpp << " Q " << c.quality;
        EXPECT_EQ(kept_stats.psnr, let_go_stats.psnr);
        EXPECT_EQ(kept_stats.mesh.triangles, let_go_stats.mesh.triangles);
        EXPECT_EQ(kept_stats.mesh.sharp_edges, let_go_stats.mesh.sharp_edges);
    }
}

// The coder keeps finite values within the half range: NaN, infinities and
// larger values are refused with a message that names the channel, the
// pixel and the fix, never coded as something else.
TEST(Codec, NonFiniteAndOutOfRangeValuesAreRefused) {
    struct Case {
        float value;
        const char* says;
    };
    for (const Case& c : {Case{std::numeric_limits<float>::quiet_NaN(), "holds NaN at pixel (5, 7); gtri stores finite"},
                          Case{std::numeric_limits<float>::infinity(), "holds +Inf at pixel (5, 7)"},
                          Case{-std::numeric_limits<float>::infinity(), "holds -Inf at pixel (5, 7)"},
                          Case{1e6f, "holds 1e+06 at pixel (5, 7), beyond the range"},
                          Case{-65505.0f, "holds -65505 at pixel (5, 7)"}}) {
        Image img = gtri_test::make_image(40, 30, 2, [&](int x, int y, int ch) {
            return x == 5 && y == 7 && ch == 1 ? c.value : 0.5f;
        });
        EncodeInput in;
        in.image = &img;
        in.pixel_type = PixelType::Float;
        in.channel_names = {"Z", "depth"};
        EncodeParams p;
        p.vertices = 50;
        std::vector<uint8_t> out;
        Status s = encode(in, p, out);
        EXPECT_FALSE(s) << c.says;
        EXPECT_NE(s.message.find(std::string("channel depth ") + c.says), std::string::npos) << s.message;
        EXPECT_NE(s.message.find(std::isfinite(c.value) ? "--mulc" : "--fixnan"), std::string::npos) << s.message;
        EXPECT_TRUE(out.empty());
    }
    // The range's ends themselves are kept.
    Image img = gtri_test::make_image(40, 30, 1, [](int x, int, int) { return x < 20 ? -65504.0f : 65504.0f; });
    EncodeParams p;
    p.vertices = 50;
    auto file = encode_ok(img, p);
    Image out;
    FileInfo info;
    ASSERT_TRUE(decode(file.data(), file.size(), out, info));
    EXPECT_NEAR(out.data[0], -65504.0f, 1.0f);
    EXPECT_NEAR(out.data[39], 65504.0f, 1.0f);
}

TEST(Codec, CorruptAndTruncatedFilesGiveClearErrors) {
    Image img = gtri_test::disc_image(64, 64);
    EncodeParams p;
    p.vertices = 120;
    auto file = encode_ok(img, p);
    for (size_t n : {size_t(0), size_t(3), size_t(10), file.size() / 2, file.size() - 1}) {
        Image out;
        FileInfo info;
        Status s = decode(file.data(), n, out, info);
        EXPECT_FALSE(s) << "truncated to " << n;
        EXPECT_FALSE(s.message.empty());
    }
    for (size_t i = 0; i < file.size(); i += 7) {
        auto bad = file;
        bad[i] ^= 0x01;
        Image out;
        FileInfo info;
        Status s = decode(bad.data(), bad.size(), out, info);
        EXPECT_FALSE(s) << "flipped byte " << i;
    }
}

// check_file agrees with decode() on good and damaged files, and a header
// that claims a far larger image than its payload describes fails there
// (the plugin checks large claims in open() before anything allocates).
TEST(Codec, CheckFileAgreesWithDecodeAndCatchesSizeClaims) {
    Image img = gtri_test::disc_image(64, 64);
    EncodeParams p;
    p.vertices = 120;
    auto file = encode_ok(img, p);
    EXPECT_TRUE(check_file(file.data(), file.size()));
    for (size_t i = 0; i < file.size(); i += 5) {
        auto bad = file;
        bad[i] ^= 0x10;
        Image out;
        FileInfo info;
        EXPECT_EQ(bool(check_file(bad.data(), bad.size())), bool(decode(bad.data(), bad.size(), out, info)))
            << "flipped byte " << i;
    }
    // The same chunks behind a header claiming 8192 x 8192 (its CRC and the
    // format's minimum length kept): the positions cannot fit that size.
    std::vector<uint8_t> claim = {'G', 'T', 'R', 'I', file[4], 0x80, 0x40, 0x80, 0x40, file[7], file[8]};
    ASSERT_EQ(file[5], 64);  // (one-byte varints in the source: 64 x 64)
    ASSERT_EQ(file[6], 64);
    const uint32_t crc = crc32(claim.data(), claim.size());
    for (int i = 0; i < 4; ++i) claim.push_back(uint8_t(crc >> (8 * i)));
    const size_t need = size_t(8192) * 8192 / 4096 + 64;
    std::vector<uint8_t> pad = {'p'};
    for (size_t v = need; v > 0; v >>= 7) pad.push_back(uint8_t((v & 127) | (v > 127 ? 0x80 : 0)));
    const size_t body_at = pad.size();
    pad.resize(pad.size() + need, 0);
    uint32_t pcrc = crc32(pad.data(), 1);
    pcrc = crc32(pad.data() + body_at, need, pcrc);
    for (int i = 0; i < 4; ++i) pad.push_back(uint8_t(pcrc >> (8 * i)));
    claim.insert(claim.end(), pad.begin(), pad.end());
    claim.insert(claim.end(), file.begin() + 13, file.end());
    FileInfo info;
    ASSERT_TRUE(read_info(claim.data(), claim.size(), info)) << "the header alone looks valid";
    EXPECT_EQ(info.width, 8192);
    Status s = check_file(claim.data(), claim.size());
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("corrupt"), std::string::npos) << s.message;
}

// parse() then render() gives exactly decode()'s pixels and mesh (the
// plugin reads large files that way, parsing in open()).
TEST(Codec, ParseThenRenderIsDecode) {
    const Image disc = gtri_test::disc_image(90, 70);
    Image colour;
    colour.resize(60, 50, 3);
    for (int c = 0; c < 3; ++c)
        for (int i = 0; i < 60 * 50; ++i) colour.plane(c)[size_t(i)] = float((i * (c + 3)) % 97) / 97.0f;
    for (const Image* img : {static_cast<const Image*>(&disc), static_cast<const Image*>(&colour)}) {
        EncodeParams p;
        p.vertices = 150;
        const std::vector<uint8_t> file = encode_ok(*img, p);
        Image decoded, rendered;
        FileInfo info;
        Mesh decoded_mesh, rendered_mesh;
        ASSERT_TRUE(decode(file.data(), file.size(), decoded, info, &decoded_mesh));
        ParsedFilePtr parsed;
        ASSERT_TRUE(parse(file.data(), file.size(), parsed));
        ASSERT_TRUE(parsed);
        EXPECT_EQ(parsed_info(*parsed).vertices, info.vertices);
        ASSERT_TRUE(render(*parsed, rendered, &rendered_mesh, 2));
        EXPECT_EQ(rendered.width, decoded.width);
        EXPECT_EQ(rendered.channels, decoded.channels);
        EXPECT_TRUE(rendered.data == decoded.data);
        EXPECT_EQ(rendered_mesh.triangles, decoded_mesh.triangles);
        EXPECT_EQ(rendered_mesh.sharp_edges, decoded_mesh.sharp_edges);
    }
    // A damaged file does not parse, and leaves nothing behind.
    EncodeParams p;
    p.vertices = 100;
    std::vector<uint8_t> file = encode_ok(disc, p);
    file.resize(file.size() / 2);
    ParsedFilePtr parsed;
    EXPECT_FALSE(parse(file.data(), file.size(), parsed));
    EXPECT_FALSE(parsed);
}

// Eight and 36 channels through the codec: one mesh, every channel's values.
TEST(Codec, ManyChannelsShareOneMesh) {
    for (int nc : {8, 36}) {
        Image img = gtri_test::make_image(60, 44, nc, [](int x, int y, int c) {
            const bool inside = (x - 28) * (x - 28) + (y - 20) * (y - 20) < 14 * 14;
            return inside ? 0.2f + 0.02f * float(c) : 0.9f - 0.01f * float(c) * float(x) / 60.0f;
        });
        EncodeInput in;
        in.image = &img;
        for (int c = 0; c < nc; ++c) in.channel_names.push_back("pass" + std::to_string(c));
        EncodeParams p;
        p.quality = 90;
        std::vector<uint8_t> file;
        EncodeStats st;
        Status s = encode(in, p, file, &st);
        ASSERT_TRUE(s) << s.message;
        Image out;
        FileInfo info;
        s = decode(file.data(), file.size(), out, info);
        ASSERT_TRUE(s) << s.message;
        EXPECT_EQ(info.version, int(kWriteVersion));
        ASSERT_EQ(out.channels, nc);
        EXPECT_EQ(info.channel_names, in.channel_names);
        for (int c = 0; c < nc; ++c) {
            double se = 0;
            for (size_t i = 0; i < size_t(60 * 44); ++i) {
                const double d = double(out.plane(c)[i]) - double(img.plane(c)[i]);
                se += d * d;
            }
            EXPECT_GT(10 * std::log10(60.0 * 44.0 / (se + 1e-20)), 30.0) << nc << " channels, channel " << c;
        }
    }
    Image wide = gtri_test::make_image(8, 8, 65, [](int, int, int) { return 0.5f; });
    EncodeInput in;
    in.image = &wide;
    std::vector<uint8_t> file;
    Status s = encode(in, EncodeParams(), file);
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("1 to 64 channels"), std::string::npos) << s.message;
}

// The default budget is for every group of up to four channels: noise
// fills whatever it is given, so 8 channels get twice the bytes of 4 and
// neither more than its share (at 64x64 the 512-byte floor rules).
TEST(Codec, DefaultBudgetGrowsWithChannelGroups) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    size_t sizes[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
        const int nc = 4 * (k + 1);
        Image img = gtri_test::make_image(64, 64, nc, [&](int, int, int) { return u(rng); });
        EncodeInput in;
        in.image = &img;
        std::vector<uint8_t> file;
        EncodeParams p;
        p.effort = 1;  // (the budget is the same at every effort)
        Status s = encode(in, p, file);
        ASSERT_TRUE(s) << s.message;
        sizes[k] = file.size();
        EXPECT_LE(file.size(), size_t(512 * (k + 1) + 64)) << nc << " channels";
    }
    EXPECT_GT(sizes[1], sizes[0] + 400);
}

// The mean relative error of the first three channels' shadows (the
// samples below 0.1) of a decode `out` of `img`.
static double shadow_error_of(const Image& img, const Image& out) {
    double sum = 0;
    int n = 0;
    for (int ch = 0; ch < 3; ++ch)
        for (size_t i = 0; i < size_t(img.width) * size_t(img.height); ++i)
            if (img.plane(ch)[i] < 0.1f) {
                sum += std::fabs(double(out.plane(ch)[i]) / img.plane(ch)[i] - 1.0);
                ++n;
            }
    return sum / n;
}

// The log transfer: a half image's colour from 0.002 to 40 keeps its
// shadows (error relative to the value), where linear coding at the same
// quality loses them; normals stay linear; the transfer round-trips.
TEST(Codec, LogTransferKeepsShadowsAndHighlights) {
    for (float v : {0.0f, 1e-7f, 6e-5f, 0.01f, 0.5f, 1.0f, 40.0f, 1000.0f, 65504.0f}) {
        EXPECT_NEAR(from_log_transfer(to_log_transfer(v)), v, 2e-6f * v + 1e-9f) << v;
        EXPECT_NEAR(from_log_transfer(to_log_transfer(-v)), -v, 2e-6f * v + 1e-9f) << v;
    }
    EXPECT_NEAR(to_log_transfer(1.0f), 1.0f, 1e-6f);
    EXPECT_LE(from_log_transfer(100.0f), 65504.0f);
    Image img = gtri_test::make_image(64, 48, 4, [](int x, int y, int c) {
        if (c == 3) return float(x) / 63.0f * 2.0f - 1.0f;  // a normal: linear
        const bool lit = (x - 40) * (x - 40) + (y - 20) * (y - 20) < 12 * 12;
        return lit ? 40.0f * (0.8f + 0.1f * float(c)) : 0.002f * (1.0f + float(c)) * (1.0f + float(y) / 48.0f);
    });
    auto shadow_error = [&](bool log_transfer, uint64_t& mask) {
        EncodeInput in;
        in.image = &img;
        in.pixel_type = PixelType::Half;
        in.channel_names = {"R", "G", "B", "N.x"};
        EncodeParams p;
        p.quality = 70;
        p.transfer = log_transfer ? EncodeParams::Transfer::Log : EncodeParams::Transfer::Linear;
        std::vector<uint8_t> file;
        Status s = encode(in, p, file);
        EXPECT_TRUE(s) << s.message;
        Container c;
        EXPECT_TRUE(parse_container(file.data(), file.size(), c));
        mask = c.header.log_channels;
        Image out;
        FileInfo info;
        EXPECT_TRUE(decode(file.data(), file.size(), out, info));
        return shadow_error_of(img, out);
    };
    uint64_t mask_log = 0, mask_linear = 0;
    const double log_err = shadow_error(true, mask_log), linear_err = shadow_error(false, mask_linear);
    EXPECT_EQ(mask_log, 7u);  // R, G, B; not N.x
    EXPECT_EQ(mask_linear, 0u);
    // (Measured: a mean of 0.10 against 1.00: linear, the shadows decode to 0.)
    EXPECT_LT(log_err, 0.2) << "log " << log_err << " linear " << linear_err;
    EXPECT_GT(linear_err, 0.6) << "log " << log_err << " linear " << linear_err;
}

// The PQ transfer (version 17): it round-trips over its range, 1.0 is 100
// cd/m^2 (P(1) about 0.508), it is monotone; an HDR image's colour takes it
// when its values lie in [0, 100], the log transfer when one does not or
// when asked for; the PQ-coded colour decodes close to the original.
TEST(Codec, PqTransferCodesHdrColourWithinItsRange) {
    EXPECT_NEAR(to_pq_transfer(100.0f), 1.0f, 1e-6f);
    EXPECT_NEAR(to_pq_transfer(1.0f), 0.50808f, 1e-4f);
    EXPECT_LT(to_pq_transfer(0.0f), 1e-6f);
    EXPECT_EQ(from_pq_transfer(0.0f), 0.0f);
    EXPECT_EQ(from_pq_transfer(2.0f), 100.0f);  // clamped to the peak
    EXPECT_EQ(from_pq_transfer(-1.0f), 0.0f);
    float last = -1.0f;
    for (float v : {0.0f, 1e-6f, 1e-4f, 0.002f, 0.01f, 0.5f, 1.0f, 7.5f, 40.0f, 99.0f, 100.0f}) {
        const float t = to_pq_transfer(v);
        EXPECT_GT(t, last) << v;
        last = t;
        EXPECT_NEAR(from_pq_transfer(t), v, 1e-5f * v + 1e-9f) << v;
    }
    auto coded = [](float top, EncodeParams::Transfer transfer, Container& c, double* shadow_error) {
        Image img = gtri_test::make_image(64, 48, 3, [top](int x, int y, int ch) {
            const bool lit = (x - 40) * (x - 40) + (y - 20) * (y - 20) < 12 * 12;
            return lit ? top * (0.2f + 0.4f * float(ch)) : 0.01f * (1.0f + float(ch)) * (1.0f + float(y) / 48.0f);
        });
        EncodeInput in;
        in.image = &img;
        in.pixel_type = PixelType::Half;
        EncodeParams p;
        p.quality = 70;
        p.transfer = transfer;
        std::vector<uint8_t> file;
        Status s = encode(in, p, file);
        EXPECT_TRUE(s) << s.message;
        EXPECT_TRUE(parse_container(file.data(), file.size(), c));
        Image out;
        FileInfo info;
        EXPECT_TRUE(decode(file.data(), file.size(), out, info));
        *shadow_error = shadow_error_of(img, out);
    };
    Container c;
    double err = 0;
    coded(40.0f, EncodeParams::Transfer::Auto, c, &err);
    EXPECT_EQ(c.header.version, kPqTransferVersion);
    EXPECT_EQ(c.header.pq_channels, 7u);
    EXPECT_EQ(c.header.log_channels, 0u);
    EXPECT_LT(err, 0.2);  // the shadows kept (a few percent; linear coding loses them)
    // Green and blue past PQ's peak, red within it (highlights of 150, 250
    // and 50): the log transfer, for the three colour channels together.
    coded(250.0f, EncodeParams::Transfer::Auto, c, &err);
    EXPECT_EQ(c.header.pq_channels, 0u);
    EXPECT_EQ(c.header.log_channels, 7u);
    EXPECT_LT(c.header.version, kPqTransferVersion);
    coded(40.0f, EncodeParams::Transfer::Log, c, &err);
    EXPECT_EQ(c.header.pq_channels, 0u);
    EXPECT_EQ(c.header.log_channels, 7u);
}

// Channels of different types (version 13): each kept in the file, and
// each deciding its own coding: the log transfer for the half and float
// colour and depth, not for the 8-bit channel of the same name family; the
// decoded values close to the original.
TEST(Codec, ChannelTypesAreKeptAndEachDecidesItsCoding) {
    Image img = gtri_test::make_image(48, 40, 4, [](int x, int y, int c) {
        const bool lit = (x - 30) * (x - 30) + (y - 18) * (y - 18) < 10 * 10;
        if (c == 3) return 5.0f + 0.1f * float(x);   // Z, float
        if (c == 2) return lit ? 1.0f : 0.25f;        // B, 8-bit
        return lit ? 12.0f : 0.01f * (1.0f + float(y) / 40.0f);
    });
    const std::vector<PixelType> types = {PixelType::Half, PixelType::Half, PixelType::UInt8, PixelType::Float};
    EncodeInput in;
    in.image = &img;
    in.pixel_type = PixelType::Half;  // (the per-channel list overrides it)
    in.channel_types = types;
    in.channel_names = {"R", "G", "B", "Z"};
    EncodeParams p;
    p.quality = 80;
    std::vector<uint8_t> file;
    EncodeStats st;
    Status s = encode(in, p, file, &st);
    ASSERT_TRUE(s) << s.message;
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    EXPECT_EQ(c.header.version, kPqTransferVersion);
    EXPECT_EQ(c.header.pixel_type, PixelType::Float);  // the widest
    EXPECT_EQ(c.header.pq_channels, 0b0011u);          // R and G; not the 8-bit B
    EXPECT_EQ(c.header.log_channels, 0b1000u);         // Z
    Image out;
    FileInfo info;
    s = decode(file.data(), file.size(), out, info);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(info.channel_types, types);
    EXPECT_EQ(info.pixel_type, PixelType::Float);
    double z_err = 0, b_err = 0;
    for (size_t i = 0; i < size_t(48 * 40); ++i) {
        z_err += std::fabs(double(out.plane(3)[i]) / img.plane(3)[i] - 1.0) / (48 * 40);
        b_err = std::max(b_err, std::fabs(double(out.plane(2)[i]) - img.plane(2)[i]));
    }
    EXPECT_LT(z_err, 0.1);  // (the mean relative error: about 0.04 at this quality)
    EXPECT_LT(b_err, 0.2);
    // One type for all: no list in the file, the header's type that one.
    in.channel_types.assign(4, PixelType::Float);
    ASSERT_TRUE(encode(in, p, file));
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    EXPECT_TRUE(c.header.channel_types.empty());
    EXPECT_EQ(c.header.pixel_type, PixelType::Float);
    // A list of the wrong length is an error.
    in.channel_types.assign(3, PixelType::Float);
    s = encode(in, p, file);
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("channel type count"), std::string::npos) << s.message;
}
