// The palette layer (format version 13, palette_coder.h): images of few
// distinct pixels held exactly, the 'L' chunk's rules, damaged bodies, and
// the encoder's use of it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "common/byte_io.h"
#include "common/crc32.h"
#include "format/container.h"
#include "enc/reduced_palette.h"
#include "format/palette_coder.h"
#include "gtri/codec.h"
#include "test_util.h"

using namespace gtri;

namespace {

// Ellipses of flat values, as the Shepp-Logan phantom: `k` values in all;
// with `levels` (255, 65535) each value a level of that many, as an integer
// image reads (clamped to [0, 1]).
Image flat_regions(int w, int h, int channels, int k, unsigned seed, int levels = 0) {
    std::mt19937 rng(seed);
    std::vector<std::array<double, 4>> blobs;
    for (int i = 0; i < 6; ++i)
        blobs.push_back({std::uniform_real_distribution<double>(0, w)(rng), std::uniform_real_distribution<double>(0, h)(rng),
                         std::uniform_real_distribution<double>(2, w / 2.0 + 2)(rng),
                         std::uniform_real_distribution<double>(2, h / 2.0 + 2)(rng)});
    return gtri_test::make_image(w, h, channels, [&](int x, int y, int c) {
        int label = 0;
        for (size_t i = 0; i < blobs.size(); ++i) {
            const double dx = (x - blobs[i][0]) / blobs[i][2], dy = (y - blobs[i][1]) / blobs[i][3];
            if (dx * dx + dy * dy < 1) label = int(i + 1) % k;
        }
        if (k > 7) label = (label * 37 + (x / 3) * 11 + (y / 5) * 5) % k;  // more values than blobs
        const float v = float(label) / float(k) * (1.0f + 0.25f * float(c)) - 0.1f * float(c);
        if (!levels) return v;
        return float(std::lround(std::clamp(double(v), 0.0, 1.0) * levels)) / float(levels);
    });
}

bool same_bits(const Image& a, const Image& b) {
    return a.data.size() == b.data.size() && std::memcmp(a.data.data(), b.data.data(), a.data.size() * 4) == 0;
}

}  // namespace

TEST(Palette, RoundTripsEveryPixelExactly) {
    // Colours of any value (version 13's floats) and of 8 and 16-bit levels
    // (version 14's levels).
    for (int levels : {0, 255, 65535})
        for (auto [w, h, channels, k] : std::vector<std::array<int, 4>>{
                 {1, 1, 1, 1}, {7, 1, 2, 2}, {1, 9, 3, 3}, {40, 30, 1, 6}, {64, 48, 4, 256}, {33, 17, 5, 40}}) {
            const Image img = flat_regions(w, h, channels, k, unsigned(w * 31 + k), levels);
            PaletteImage p;
            ASSERT_TRUE(make_palette_image(img, p)) << w << "x" << h;
            EXPECT_LE(p.size(), k);
            // Every form a writer can give: version 16's, 15's, and 14's and 13's.
            for (int asked : {kPaletteMixedVersion, kPaletteLabelFormVersion, kPaletteLevelsVersion}) {
                std::vector<uint8_t> body;
                const int version = encode_palette(p, body, false, asked);
                // (Floats that happen to be levels, as 0 and 1, are written as levels.)
                if (asked >= kPaletteLabelFormVersion) {
                    EXPECT_EQ(version, asked);
                    if (levels == 255) {
                        EXPECT_EQ(body[varint_size(uint64_t(p.size()))], kPaletteLevels8) << k;
                    }
                } else if (levels) {
                    EXPECT_EQ(version, kPaletteLevelsVersion);
                    if (levels == 255) {
                        EXPECT_EQ(body[varint_size(uint64_t(p.size()))], kPaletteLevels8);
                    }
                }
                Image out;
                out.resize(w, h, channels);
                Status s = decode_palette(body.data(), body.size(), version, w, h, channels, &out);
                ASSERT_TRUE(s) << s.message;
                EXPECT_TRUE(same_bits(out, img)) << w << "x" << h << " k " << k << " levels " << levels;
                EXPECT_TRUE(decode_palette(body.data(), body.size(), version, w, h, channels, nullptr));
            }
        }
    // Levels cost a fraction of floats: 250 colours of 3 channels.
    {
        const Image img = flat_regions(120, 100, 3, 250, 17, 255);
        PaletteImage p;
        ASSERT_TRUE(make_palette_image(img, p));
        std::vector<uint8_t> levels_body;
        ASSERT_EQ(encode_palette(p, levels_body), kPaletteMixedVersion);
        PaletteImage as_floats = p;
        for (float& v : as_floats.colours) v = std::nextafter(v, 2.0f);  // (no longer levels)
        std::vector<uint8_t> float_body;
        ASSERT_EQ(encode_palette(as_floats, float_body), kPaletteMixedVersion);
        EXPECT_LT(levels_body.size() + size_t(p.size()) * 3 * 3, float_body.size())
            << levels_body.size() << " against " << float_body.size();
    }
    // Flat regions cost little: the phantom-like image under a byte a row.
    const Image img = flat_regions(200, 160, 1, 6, 3);
    PaletteImage p;
    ASSERT_TRUE(make_palette_image(img, p));
    std::vector<uint8_t> body;
    encode_palette(p, body);
    EXPECT_LT(body.size(), 160u * 2) << body.size();
    // Past 256 distinct pixels there is no palette form.
    const Image many = gtri_test::make_image(40, 30, 1, [](int x, int y, int) { return float(y * 40 + x) / 1200.0f; });
    EXPECT_FALSE(make_palette_image(many, p));
}

// A limit stops the coding of a body that cannot fit (0 returned) and
// leaves one that fits as it is without it, at the limit too.
TEST(Palette, ALimitStopsABodyThatCannotFit) {
    const Image img = flat_regions(160, 120, 3, 60, 9, 255);
    PaletteImage p;
    ASSERT_TRUE(make_palette_image(img, p));
    for (int version : {kPaletteMixedVersion, kPaletteLabelFormVersion, kPaletteLevelsVersion}) {
        std::vector<uint8_t> whole;
        const int v = encode_palette(p, whole, false, version);
        ASSERT_GT(v, 0);
        for (size_t limit : {whole.size(), whole.size() + 100}) {
            std::vector<uint8_t> body;
            EXPECT_EQ(encode_palette(p, body, false, version, nullptr, limit), v) << limit;
            EXPECT_EQ(body, whole);
        }
        for (size_t limit : {size_t(0), whole.size() / 2, whole.size() - 8}) {
            std::vector<uint8_t> body;
            EXPECT_EQ(encode_palette(p, body, false, version, nullptr, limit), 0) << limit << " of " << whole.size();
        }
    }
}

TEST(Palette, DamagedBodiesAreErrorsOrExactPaints) {
    Image out;
    out.resize(48, 40, 3);
    for (auto [levels, asked] : std::vector<std::pair<int, int>>{
             {0, kPaletteMixedVersion}, {255, kPaletteMixedVersion}, {0, kPaletteLabelFormVersion},
             {255, kPaletteLabelFormVersion}, {0, 13}, {255, kPaletteLevelsVersion}}) {
        const Image img = flat_regions(48, 40, 3, 9, 5, levels);
        PaletteImage p;
        ASSERT_TRUE(make_palette_image(img, p));
        std::vector<uint8_t> body;
        const int version = encode_palette(p, body, false, asked);
        // Every cut is an error (the labels' coder runs out).
        for (size_t n = 0; n < body.size(); ++n)
            EXPECT_FALSE(decode_palette(body.data(), n, version, 48, 40, 3, &out)) << n << " levels " << levels;
        // Every flipped byte: an error, or a paint of finite colours in range.
        std::mt19937 rng(7);
        for (size_t i = 0; i < body.size(); ++i) {
            std::vector<uint8_t> bad = body;
            bad[i] ^= uint8_t(1 + rng() % 255);
            if (decode_palette(bad.data(), bad.size(), version, 48, 40, 3, &out)) {
                for (float v : out.data) EXPECT_TRUE(std::isfinite(v) && std::fabs(v) <= 65504.0f);
            }
        }
    }
    // The body with its label model byte (at `at`) set to each of `models`:
    // an error that names it.
    auto expect_unknown_model = [&](const std::vector<uint8_t>& body, size_t at, int version,
                                    std::initializer_list<uint8_t> models) {
        for (uint8_t model : models) {
            std::vector<uint8_t> bad = body;
            bad[at] = model;
            const Status s = decode_palette(bad.data(), bad.size(), version, 48, 40, 3, &out);
            EXPECT_FALSE(s) << int(model);
            EXPECT_NE(s.message.find("unknown palette label model"), std::string::npos) << s.message;
        }
    };
    // A label model version 16 does not know: any but 0 (version 15's
    // keyed tree, 1, included).
    {
        const Image img = flat_regions(48, 40, 3, 9, 5, 255);
        PaletteImage p;
        ASSERT_TRUE(make_palette_image(img, p));
        std::vector<uint8_t> body;
        ASSERT_EQ(encode_palette(p, body), kPaletteMixedVersion);
        const size_t form = varint_size(uint64_t(p.size()));
        expect_unknown_model(body, form + 1, kPaletteMixedVersion, {1, 2, 0x80});
    }
    // A label model and a colour form version 15 does not know.
    {
        const Image img = flat_regions(48, 40, 3, 9, 5, 255);
        PaletteImage p;
        ASSERT_TRUE(make_palette_image(img, p));
        std::vector<uint8_t> body;
        ASSERT_EQ(encode_palette(p, body, false, kPaletteLabelFormVersion), kPaletteLabelFormVersion);
        const size_t form = varint_size(uint64_t(p.size()));
        expect_unknown_model(body, form + 1, kPaletteLabelFormVersion, {2, 0x81, 0xFF});
        std::vector<uint8_t> bad = body;
        bad[form] = 3;
        const Status s = decode_palette(bad.data(), bad.size(), kPaletteLabelFormVersion, 48, 40, 3, &out);
        EXPECT_NE(s.message.find("unknown palette colour form"), std::string::npos) << s.message;
        // Floats (form 0) are version 15's only: in 14 the same byte is corrupt.
        bad[form] = kPaletteFloats;
        EXPECT_FALSE(decode_palette(bad.data(), bad.size(), kPaletteLevelsVersion, 48, 40, 3, &out));
        // A cut inside the model byte.
        EXPECT_FALSE(decode_palette(body.data(), form + 1, kPaletteLabelFormVersion, 48, 40, 3, &out));
    }
    // A colour form version 14 does not know.
    {
        const std::vector<uint8_t> bad = {2, 3, 0, 0, 0, 0};
        const Status s = decode_palette(bad.data(), bad.size(), kPaletteLevelsVersion, 48, 40, 3, &out);
        EXPECT_FALSE(s);
        EXPECT_NE(s.message.find("unknown palette colour form"), std::string::npos) << s.message;
    }
    // Sizes and colours a body may not have.
    auto with_header = [&](uint64_t k, float colour) {
        std::vector<uint8_t> b;
        b.push_back(uint8_t(k & 0x7F) | (k > 127 ? 0x80 : 0));
        if (k > 127) b.push_back(uint8_t(k >> 7));
        for (uint64_t i = 0; i < k * 3 && i < 3000; ++i) {
            uint32_t u;
            std::memcpy(&u, &colour, 4);
            for (int j = 0; j < 4; ++j) b.push_back(uint8_t(u >> (8 * j)));
        }
        b.insert(b.end(), 16, 0);
        return b;
    };
    for (const auto& [bad, says] : std::vector<std::pair<std::vector<uint8_t>, const char*>>{
             {with_header(0, 0.5f), "bad palette size"},
             {with_header(257, 0.5f), "bad palette size"},
             {with_header(2, NAN), "bad palette colour"},
             {with_header(2, 1e6f), "bad palette colour"},
             {std::vector<uint8_t>{5, 0, 0}, "truncated"}}) {
        Status s = decode_palette(bad.data(), bad.size(), 13, 48, 40, 3, &out);
        EXPECT_FALSE(s) << says;
        EXPECT_NE(s.message.find(says), std::string::npos) << s.message;
    }
    // More colours than pixels.
    std::vector<uint8_t> three = with_header(3, 0.5f);
    EXPECT_FALSE(decode_palette(three.data(), three.size(), 13, 2, 1, 3, &out));
}

// The 'L' chunk: only from version 13, at most once, not empty, never
// beside a texture layer.
TEST(Palette, ChunkRules) {
    Header h;
    h.width = 40;
    h.height = 30;
    h.channels = 1;
    h.version = 12;
    std::vector<uint8_t> file;
    write_container(h, {}, {}, {1, 2, 3}, file);
    const std::vector<uint8_t> body = {1, 0, 0, 0, 0, 9, 9, 9, 9};
    const std::vector<uint8_t> with = with_palette_chunk(file, body);
    Container c;
    ASSERT_TRUE(parse_container(with.data(), with.size(), c));
    EXPECT_EQ(c.header.version, 13);
    ASSERT_TRUE(c.palette != nullptr);
    EXPECT_EQ(std::vector<uint8_t>(c.palette, c.palette + c.palette_size), body);
    for (const auto& [bad, says] : std::vector<std::pair<std::vector<uint8_t>, const char*>>{
             {with_palette_chunk(with, body), "unexpected palette chunk"},
             {with_palette_chunk(file, {}), "unexpected palette chunk"},
             {with_texture_chunk(with, {1, 2}), "a palette and a texture layer together"}}) {
        Status s = parse_container(bad.data(), bad.size(), c);
        EXPECT_FALSE(s) << says;
        EXPECT_NE(s.message.find(says), std::string::npos) << s.message;
    }
    // The same chunk in a version 12 file is an error.
    std::vector<uint8_t> old = with;
    old[4] = 12;
    const uint32_t crc = crc32(old.data(), 9);
    for (int i = 0; i < 4; ++i) old[9 + size_t(i)] = uint8_t(crc >> (8 * i));
    Status s = parse_container(old.data(), old.size(), c);
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("unexpected palette chunk"), std::string::npos) << s.message;
}

// The encoder: a flat image under a rate it fits is written exactly (its
// decode every sample as it was, at every size a box of that); off, or
// under a quality, the mesh as before; a photograph-like image has none.
TEST(Palette, EncoderWritesFlatImagesExactly) {
    const Image img = flat_regions(96, 72, 1, 6, 11);
    EncodeInput in;
    in.image = &img;
    EncodeParams p;
    p.target_bpp = 0.4;
    std::vector<uint8_t> file;
    EncodeStats st;
    Status s = encode(in, p, file, &st);
    ASSERT_TRUE(s) << s.message;
    EXPECT_GT(st.palette_bits, 0u);
    EXPECT_EQ(st.psnr, 99.0);
    EXPECT_LE(file.size(), size_t(0.4 * 96 * 72 / 8));
    Image out;
    FileInfo info;
    ASSERT_TRUE(decode(file.data(), file.size(), out, info));
    EXPECT_TRUE(same_bits(out, img));
    EXPECT_EQ(info.palette_bytes * 8, st.palette_bits);
    EXPECT_EQ(info.version, kPaletteMixedVersion);
    {
        // (Colours that are not levels: floats.)
        Container c;
        ASSERT_TRUE(parse_container(file.data(), file.size(), c));
        ASSERT_GT(c.palette_size, 1u);
        EXPECT_EQ(c.palette[1], kPaletteFloats);
    }
    // Half size: the box mean of the exact image.
    ParsedFilePtr f;
    ASSERT_TRUE(parse(file.data(), file.size(), f));
    Image half;
    ASSERT_TRUE(render_resampled(*f, 48, 36, half));
    for (int y = 0; y < 36; ++y)
        for (int x = 0; x < 48; ++x) {
            const float* q = img.plane(0);
            const double mean = (double(q[(2 * y) * 96 + 2 * x]) + q[(2 * y) * 96 + 2 * x + 1] +
                                 q[(2 * y + 1) * 96 + 2 * x] + q[(2 * y + 1) * 96 + 2 * x + 1]) / 4;
            ASSERT_NEAR(half.plane(0)[size_t(y) * 48 + x], mean, 1e-6) << x << "," << y;
        }
    // Off: the mesh.
    p.palette = false;
    ASSERT_TRUE(encode(in, p, file, &st));
    EXPECT_EQ(st.palette_bits, 0u);
    ASSERT_TRUE(read_info(file.data(), file.size(), info));
    EXPECT_EQ(info.palette_bytes, 0u);
    // A rate it does not fit: the mesh.
    p.palette = true;
    p.target_bpp = 0.01;
    s = encode(in, p, file, &st);
    if (s) {
        EXPECT_EQ(st.palette_bits, 0u);
    }
    // Under a quality: the mesh (an exact file is above every window).
    p.target_bpp = 0;
    p.quality = 50;
    ASSERT_TRUE(encode(in, p, file, &st));
    EXPECT_EQ(st.palette_bits, 0u);
    // Without a rate or a quality: the palette, within the default's
    // budget, so without the search (the progress goes from 0 to 1 at once).
    p.quality = -1;
    std::vector<float> shares;
    p.progress = [&](float done) {
        shares.push_back(done);
        return false;
    };
    ASSERT_TRUE(encode(in, p, file, &st));
    EXPECT_GT(st.palette_bits, 0u);
    EXPECT_EQ(shares, (std::vector<float>{0.0f, 1.0f}));
    p.progress = nullptr;
    // A smooth image has no palette form, and gets none.
    const Image smooth = gtri_test::disc_image(64, 48);
    in.image = &smooth;
    p.target_bpp = 1.0;
    ASSERT_TRUE(encode(in, p, file, &st));
    EXPECT_EQ(st.palette_bits, 0u);
}

// A recorded palette file decodes to the 64 x 48 crop at (x0, y0) of a test
// image, every sample within a float ulp and on its 8-bit level (the test
// reads the PNG through OIIO, which multiplies by 1/255 where the decoder
// divides by 255).
static void expect_palette_file_is_the_crop(const char* name, int version, const char* image, int x0, int y0) {
    const std::vector<uint8_t> file = gtri_test::read_testimage(name);
    Image ref;
    ASSERT_TRUE(gtri_test::load_test_image(image, ref));
    Image out;
    FileInfo info;
    Status s = decode(file.data(), file.size(), out, info);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(info.version, version);
    EXPECT_GT(info.palette_bytes, 0u);
    ASSERT_EQ(out.width, 64);
    ASSERT_EQ(out.height, 48);
    ASSERT_EQ(out.channels, ref.channels);
    const Image crop = gtri_test::crop(ref, x0, y0, 64, 48);
    for (size_t i = 0; i < out.data.size(); ++i) {
        ASSERT_NEAR(out.data[i], crop.data[i], 1e-7) << i;
        ASSERT_EQ(std::lround(out.data[i] * 255.0), std::lround(crop.data[i] * 255.0)) << i;
    }
}

TEST(Palette, VersionThirteenPaletteFilesDecodeAsRecorded) {
    // Written by the first palette encoder through the plugin (a 64 x 48
    // crop of the Shepp-Logan phantom from (168, 176), 8-bit grey, at 0.5
    // bpp): every pixel of the crop exactly.
    expect_palette_file_is_the_crop("v13_phantom_palette64.gtri", 13, "phantom.png", 168, 176);
}

TEST(Palette, VersionFourteenLevelPaletteFilesDecodeAsRecorded) {
    // Written by the first encoder of palette levels through the plugin (a
    // 64 x 48 crop of the horse silhouette from (16, 208), 8-bit RGBA, 113
    // distinct pixels, at 4 bpp): every sample of the crop.
    expect_palette_file_is_the_crop("v14_horse_palette64.gtri", kPaletteLevelsVersion, "horse.png", 16, 208);
}

TEST(Palette, VersionFifteenPaletteFilesDecodeAsRecorded) {
    // Written by the first encoder of version 15's label models through the
    // plugin (a 64 x 48 crop of pic5 from (120, 100), 8-bit RGB, 65 distinct
    // pixels, at 8 bpp): every sample of the crop.
    expect_palette_file_is_the_crop("v15_pic5_palette64.gtri", kPaletteLabelFormVersion, "pic5.png", 120, 100);
}

TEST(Palette, VersionSixteenPaletteFilesDecodeAsRecorded) {
    // Written by the first encoder of version 16's mixed label models through
    // the plugin (the same crop of pic5 as version 15's, at 8 bpp): every
    // sample of the crop.
    expect_palette_file_is_the_crop("v16_pic5_palette64.gtri", kPaletteMixedVersion, "pic5.png", 120, 100);
}

TEST(Palette, IntegerImagesTakeLevelsFromEitherRounding) {
    // The horse crop as OIIO converts 8-bit samples (level × 1/255, which
    // for about half the levels is not level / 255 in the last bit): as an
    // 8-bit image its colours are levels (version 14) and the file reads
    // back every level; the same floats as a float image must come back bit
    // for bit, so their colours stay floats (version 13).
    Image ref;
    ASSERT_TRUE(gtri_test::load_test_image("horse.png", ref));
    const Image img = gtri_test::crop(ref, 16, 208, 64, 48);
    for (PixelType type : {PixelType::UInt8, PixelType::Float}) {
        EncodeInput in;
        in.image = &img;
        in.pixel_type = type;
        in.alpha_channel = 3;
        EncodeParams p;
        p.target_bpp = 8;  // (the float colours alone are 1,808 bytes)
        p.effort = 1;
        std::vector<uint8_t> file;
        EncodeStats st;
        ASSERT_TRUE(encode(in, p, file, &st));
        EXPECT_GT(st.palette_bits, 0u);
        FileInfo info;
        Image out;
        ASSERT_TRUE(decode(file.data(), file.size(), out, info));
        // (Float colour within [0, 100] names the PQ transfer: version 17.)
        EXPECT_EQ(info.version, type == PixelType::UInt8 ? kPaletteMixedVersion : kPqTransferVersion);
        Container c;
        ASSERT_TRUE(parse_container(file.data(), file.size(), c));
        ASSERT_GT(c.palette_size, 2u);
        ByteReader r(c.palette, c.palette_size);
        r.varint();
        const int form = r.u8();
        if (type == PixelType::UInt8) {
            EXPECT_EQ(form, int(kPaletteLevels8));
            for (size_t i = 0; i < out.data.size(); ++i)
                ASSERT_EQ(std::lround(out.data[i] * 255.0), std::lround(img.data[i] * 255.0)) << i;
        } else {
            EXPECT_EQ(form, int(kPaletteFloats));
            EXPECT_TRUE(same_bits(out, img));
        }
    }
}

TEST(ReducedPalette, TheMostFrequentColoursAndEachPixelsNearest) {
    // Three flat colours, each with a shade beside it on a few pixels.
    const float flat[3] = {0.1f, 0.5f, 0.9f};
    const Image img = gtri_test::make_image(30, 20, 1, [&](int x, int y, int) {
        const int region = x / 10;
        return (x + y) % 7 == 0 ? flat[region] + 0.04f * float(1 + y % 3) : flat[region];
    });
    ColourCounts counts;
    ASSERT_TRUE(count_colours(img, 1000, counts));
    ASSERT_GE(counts.size(), 6u);
    for (size_t i = 1; i < counts.size(); ++i) EXPECT_GE(counts.counts[i - 1], counts.counts[i]);
    int shaded = 0;
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 30; ++x) shaded += (x + y) % 7 == 0;
    EXPECT_DOUBLE_EQ(covered_share(counts, 3), double(600 - shaded) / 600.0);
    EXPECT_DOUBLE_EQ(covered_share(counts, int(counts.size())), 1.0);
    EXPECT_FALSE(count_colours(img, 3, counts));
    ASSERT_TRUE(count_colours(img, 1000, counts));
    const PaletteImage p = reduced_palette(counts, 30, 20, 3, 0, 0);  // (no iterations)
    ASSERT_EQ(p.size(), 3);
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::count(flat, flat + 3, p.colours[size_t(i)]) == 1) << p.colours[size_t(i)];
    // Every pixel the flat colour nearest to it: its own region's.
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 30; ++x)
            ASSERT_EQ(p.colours[p.labels[size_t(y) * 30 + x]], flat[x / 10]) << x << "," << y;
}

// The drawing shortcut (encoder.cpp): under a rate, a drawing whose
// reduced palette reaches the floor and leads effort 1's mesh by more than
// the margin (a crop of pic5 at 0.3 bpp: 44.9 against 28.4 dB) gets the
// palette file with no search, so that its progress stays in the trial's tenth of the bar until
// the end; the whole search, asked for by name, finds no better file; with
// the palette off the file is a mesh.
TEST(ReducedPalette, ADrawingFarAheadOfEffortOneSkipsTheSearch) {
    Image pic5;
    ASSERT_TRUE(gtri_test::load_test_image("pic5.png", pic5));
    const Image img = gtri_test::crop(pic5, 100, 80, 160, 120);
    EncodeInput in;
    in.image = &img;
    EncodeParams p;
    p.target_bpp = 0.3;
    std::vector<float> shares;
    p.progress = [&](float s) {
        shares.push_back(s);
        return false;
    };
    std::vector<uint8_t> file;
    EncodeStats st;
    ASSERT_TRUE(encode(in, p, file, &st));
    EXPECT_GT(st.palette_bits, 0u);
    EXPECT_GT(st.psnr, 42.0);
    ASSERT_GE(shares.size(), 2u);
    EXPECT_EQ(shares.back(), 1.0f);
    for (size_t i = 0; i + 1 < shares.size(); ++i) EXPECT_LE(shares[i], 0.1f + 1e-6f) << i;
    EncodeParams searched = p;
    searched.progress = nullptr;
    searched.effort = 3;
    std::vector<uint8_t> full;
    EncodeStats full_st;
    ASSERT_TRUE(encode(in, searched, full, &full_st));
    EXPECT_LE(full_st.psnr, st.psnr);
    EXPECT_EQ(full, file);
    searched.effort = 0;
    searched.palette = false;
    ASSERT_TRUE(encode(in, searched, full, &full_st));
    EXPECT_EQ(full_st.palette_bits, 0u);
    EXPECT_LT(full_st.psnr + 5.0, st.psnr);
}

TEST(ReducedPalette, ADrawingOfManyShadesGetsItsFlatColoursUnderARate) {
    // Flat regions with anti-aliased shades along their borders: past 256
    // distinct pixels, so no exact palette; under a rate the reduced
    // palette beats the mesh's file, and the encoder reports its PSNR.
    const Image img = gtri_test::make_image(160, 120, 3, [](int x, int y, int c) {
        double cover = 0;  // of four discs, anti-aliased
        for (int i = 0; i < 4; ++i) {
            const double d = std::hypot(x - (25.3 + 37.1 * i), y - (30.7 + 20.2 * (i % 2))) - (13.3 + 2.9 * i);
            cover = std::max(cover, std::clamp(0.5 - d, 0.0, 1.0));
        }
        const double bar = (x / 20) % 2 ? 0.8 : 0.3;
        return float(cover * (0.2 + 0.3 * c) + (1 - cover) * bar * (c == 1 ? 0.5 : 1.0));
    });
    ColourCounts counts;
    ASSERT_TRUE(count_colours(img, 100000, counts));
    ASSERT_GT(counts.size(), size_t(kMaxPaletteColours));
    EncodeInput in;
    in.image = &img;
    EncodeParams p;
    p.target_bpp = 0.5;
    p.effort = 1;
    std::vector<uint8_t> with, without;
    EncodeStats ws, wos;
    ASSERT_TRUE(encode(in, p, with, &ws));
    p.palette = false;
    ASSERT_TRUE(encode(in, p, without, &wos));
    EXPECT_GT(ws.palette_bits, 0u);
    EXPECT_GT(ws.psnr, wos.psnr + 1.0) << ws.psnr << " against " << wos.psnr;
    EXPECT_LE(with.size(), size_t(0.5 * 160 * 120 / 8));
    Image out;
    FileInfo info;
    ASSERT_TRUE(decode(with.data(), with.size(), out, info));
    // (The PSNR of the 8-bit image the file reads as, against the input.)
    auto level = [](float v) { return double(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)) / 255.0; };
    double se = 0;
    for (size_t i = 0; i < out.data.size(); ++i) se += std::pow(level(out.data[i]) - double(img.data[i]), 2);
    EXPECT_NEAR(10 * std::log10(double(out.data.size()) / se), ws.psnr, 0.05);
}

TEST(Palette, VersionFifteenModelsCostLessAndTheKeyedTreeIsTheBodysChoice) {
    // Many colours in small patches (each beside a few others): version 15's
    // wide contexts and a tree per west label against version 14's model;
    // the body says which tree it used, and the decoder follows it.
    const Image img = gtri_test::make_image(128, 96, 3, [](int x, int y, int c) {
        const int patch = ((x / 6) * 7 + (y / 5) * 3) % 40;
        const int shade = (x + 2 * y) % 9 == 0 ? 1 : 0;  // a sprinkle of the patch's neighbour colour
        return float(((patch + shade) * 6 + c * 17) % 256) / 255.0f;
    });
    PaletteImage p;
    ASSERT_TRUE(make_palette_image(img, p));
    std::vector<uint8_t> v14, v15, v16;
    ASSERT_EQ(encode_palette(p, v14, false, kPaletteLevelsVersion), kPaletteLevelsVersion);
    ASSERT_EQ(encode_palette(p, v15, false, kPaletteLabelFormVersion), kPaletteLabelFormVersion);
    EXPECT_LT(v15.size() * 10, v14.size() * 9) << v15.size() << " against " << v14.size();
    // Version 16's mixed models: less again, and the same pixels.
    ASSERT_EQ(encode_palette(p, v16), kPaletteMixedVersion);
    EXPECT_LT(v16.size() * 10, v15.size() * 9) << v16.size() << " against " << v15.size();
    {
        Image out;
        out.resize(128, 96, 3);
        ASSERT_TRUE(decode_palette(v16.data(), v16.size(), kPaletteMixedVersion, 128, 96, 3, &out));
        EXPECT_TRUE(same_bits(out, img));
        // Read as version 15 the same bits are not the image.
        if (decode_palette(v16.data(), v16.size(), kPaletteLabelFormVersion, 128, 96, 3, &out)) {
            EXPECT_FALSE(same_bits(out, img));
        }
    }
    const size_t model = varint_size(uint64_t(p.size())) + 1;
    ASSERT_LT(model, v15.size());
    EXPECT_EQ(v15[model], kPaletteKeyedTree);  // (40 colours, each beside a few)
    Image out;
    out.resize(128, 96, 3);
    ASSERT_TRUE(decode_palette(v15.data(), v15.size(), kPaletteLabelFormVersion, 128, 96, 3, &out));
    EXPECT_TRUE(same_bits(out, img));
    // The other tree's reading of the same bits is not the image.
    std::vector<uint8_t> other = v15;
    other[model] = 0;
    Image wrong;
    wrong.resize(128, 96, 3);
    if (decode_palette(other.data(), other.size(), kPaletteLabelFormVersion, 128, 96, 3, &wrong)) {
        EXPECT_FALSE(same_bits(wrong, img));
    }
}

TEST(Palette, TheRateDistortionChoiceTradesErrorForBits) {
    // Anti-aliased discs reduced to 12 colours: lambda 0 is the nearest
    // colours' body, bit for bit; a larger lambda a smaller body whose extra
    // squared error stays under lambda × the bits it saved (each pixel's
    // choice saves more bits than its error is worth), and larger still
    // smaller again.
    const Image img = gtri_test::make_image(120, 90, 3, [](int x, int y, int c) {
        double cover = 0;
        for (int i = 0; i < 3; ++i) {
            const double d = std::hypot(x - (22.3 + 36.1 * i), y - (40.7 + 9.2 * i)) - (12.3 + 3.9 * i);
            cover = std::max(cover, std::clamp(0.5 - d, 0.0, 1.0));
        }
        return float(cover * (0.1 + 0.35 * c) + (1 - cover) * 0.9);
    });
    ColourCounts counts;
    ASSERT_TRUE(count_colours(img, 100000, counts));
    const PaletteImage p = reduced_palette(counts, 120, 90, 12, 0);
    std::vector<uint8_t> plain, none;
    encode_palette(p, plain);
    LabelChoice zero{&img, 0.0};
    encode_palette(p, none, false, kPaletteMixedVersion, &zero);
    EXPECT_EQ(plain, none);
    auto sse = [&](const std::vector<uint8_t>& body) {
        Image out;
        out.resize(120, 90, 3);
        EXPECT_TRUE(decode_palette(body.data(), body.size(), kPaletteMixedVersion, 120, 90, 3, &out));
        double e = 0;
        for (size_t i = 0; i < out.data.size(); ++i) e += std::pow(double(out.data[i]) - img.data[i], 2);
        return e;
    };
    const double base = sse(plain);
    // Priced with the models as they stand and with the nearest colours'
    // final ones: both trade, and differently.
    std::vector<uint8_t> by_pricing[2];
    for (bool frozen : {false, true}) {
        size_t last = plain.size();
        for (double lambda : {0.002, 0.02}) {
            LabelChoice choice{&img, lambda, frozen};
            std::vector<uint8_t> body;
            encode_palette(p, body, false, kPaletteMixedVersion, &choice);
            EXPECT_LT(body.size(), last) << lambda << " frozen " << frozen;
            const double saved_bits = 8.0 * (double(plain.size()) - double(body.size()));
            EXPECT_GT(sse(body), base) << lambda;
            EXPECT_LT(sse(body) - base, lambda * saved_bits * 1.5 + 1e-9)
                << lambda << " frozen " << frozen << " saved " << saved_bits;
            last = body.size();
            by_pricing[frozen] = body;
        }
    }
    EXPECT_NE(by_pricing[0], by_pricing[1]);
}

TEST(ReducedPalette, LloydsIterationsLowerTheErrorAndKeepLevels) {
    // Two flat colours and a ramp of shades between them (an anti-aliased
    // side): three colours by frequency leave the ramp's far end to a flat
    // one; the iterations move the third to the ramp's middle, and every
    // colour stays a level of 255 when asked.
    const Image img = gtri_test::make_image(64, 16, 1, [](int x, int, int) {
        if (x < 24) return 0.2f;
        if (x >= 40) return 0.8f;
        return float(std::lround((0.2 + 0.6 * (x - 23) / 17.0) * 255)) / 255.0f;
    });
    ColourCounts counts;
    ASSERT_TRUE(count_colours(img, 1000, counts));
    auto sse = [&](const PaletteImage& p) {
        double e = 0;
        for (size_t i = 0; i < p.labels.size(); ++i) e += std::pow(double(p.colours[p.labels[i]]) - img.data[i], 2);
        return e;
    };
    const PaletteImage frequent = reduced_palette(counts, 64, 16, 3, 255, 0);
    const PaletteImage moved = reduced_palette(counts, 64, 16, 3, 255);
    EXPECT_LT(sse(moved), 0.5 * sse(frequent)) << sse(moved) << " against " << sse(frequent);
    for (float v : moved.colours) EXPECT_EQ(float(std::lround(v * 255.0)) / 255.0f, v) << v;
    for (int i = 0; i < 2; ++i)  // (the flats stay near, taking the ramp's ends)
        EXPECT_NEAR(frequent.colours[size_t(i)], moved.colours[size_t(i)], 0.03) << i;
    // Every pixel takes the nearest of the moved colours.
    for (size_t i = 0; i < moved.labels.size(); ++i)
        for (int j = 0; j < 3; ++j)
            ASSERT_LE(std::fabs(moved.colours[moved.labels[i]] - img.data[i]),
                      std::fabs(moved.colours[size_t(j)] - img.data[i]) + 1e-7f);
}
