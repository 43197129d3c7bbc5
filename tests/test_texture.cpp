// The texture layer (format version 12; its spatial transform, version 14):
// the 9/7 wavelet, the coefficient coder, the 'X' chunk in the container,
// hostile layers, and the encoder's use of it on a photograph-like image.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "common/byte_io.h"
#include "common/crc32.h"
#include "common/plane_resample.h"
#include "common/wavelet.h"
#include "enc/texture_layer.h"
#include "format/container.h"
#include "format/texture_coder.h"
#include "gtri/codec.h"
#include "test_util.h"

using namespace gtri;
using namespace gtri_test;

namespace {

std::vector<float> noise_planes(int w, int h, int channels, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> n(0.0f, 0.1f);
    std::vector<float> v(size_t(w) * size_t(h) * size_t(channels));
    for (size_t i = 0; i < v.size(); ++i) v[i] = n(rng) + 0.2f * std::sin(float(i % size_t(w)) * 0.1f);
    return v;
}

double rms(const std::vector<float>& a, const std::vector<float>& b) {
    double s = 0;
    for (size_t i = 0; i < a.size(); ++i) s += double(a[i] - b[i]) * double(a[i] - b[i]);
    return std::sqrt(s / double(a.size()));
}

// A textured image: a smooth gradient with a dark disc and fine noise, the
// kind a linear spline leaves most of in its residual.
Image textured_image(int w, int h) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.08f, 0.08f);
    return make_image(w, h, 1, [&](int x, int y, int) {
        const float dx = float(x - w / 2), dy = float(y - h / 2);
        const float disc = dx * dx + dy * dy < float(w * w) / 16.0f ? -0.3f : 0.0f;
        return std::clamp(0.5f + 0.3f * std::sin(float(x) * 0.37f) * std::cos(float(y) * 0.23f) + disc + u(rng),
                          0.0f, 1.0f);
    });
}

}  // namespace

TEST(Wavelet, InverseUndoesForwardAtAnySize) {
    const int sizes[][2] = {{1, 1}, {1, 9}, {9, 1}, {2, 2}, {3, 5}, {17, 8}, {64, 64}, {101, 37}, {640, 16}};
    for (const auto& s : sizes) {
        const int w = s[0], h = s[1];
        const std::vector<float> orig = noise_planes(w, h, 1, unsigned(w * 131 + h));
        for (int levels = 0; levels <= kMaxWaveletLevels; ++levels) {
            std::vector<float> v = orig;
            forward_dwt97(v.data(), w, h, levels);
            inverse_dwt97(v.data(), w, h, levels);
            EXPECT_LT(rms(v, orig), 1e-5) << w << "x" << h << " levels " << levels;
        }
    }
}

// The column pass runs the columns in batches (cache lines): every column
// must come out bit for bit as the same samples transformed as one row (a
// line alone), at widths that leave a partial batch, one level each way.
TEST(Wavelet, ColumnBatchesAreEachColumnAlone) {
    for (const auto& s : {std::pair<int, int>{37, 23}, {16, 9}, {5, 64}}) {
        const int w = s.first, h = s.second;
        const std::vector<float> orig = noise_planes(w, h, 1, unsigned(w * 7 + h));
        for (bool forward : {true, false}) {
            std::vector<float> batched = orig;
            (forward ? forward_dwt97 : inverse_dwt97)(batched.data(), w, h, 1);
            // The same by rows alone: a 1-level transform of a plane one row
            // high is the row pass only. Forward: rows, then the columns as
            // rows; inverse: the columns first.
            std::vector<float> alone = orig;
            auto rows = [&] {
                for (int y = 0; y < h; ++y) (forward ? forward_dwt97 : inverse_dwt97)(alone.data() + size_t(y) * w, w, 1, 1);
            };
            auto columns = [&] {
                std::vector<float> col(static_cast<size_t>(h));
                for (int x = 0; x < w; ++x) {
                    for (int y = 0; y < h; ++y) col[size_t(y)] = alone[size_t(y) * w + x];
                    (forward ? forward_dwt97 : inverse_dwt97)(col.data(), h, 1, 1);
                    for (int y = 0; y < h; ++y) alone[size_t(y) * w + x] = col[size_t(y)];
                }
            };
            if (forward) {
                rows();
                columns();
            } else {
                columns();
                rows();
            }
            for (size_t i = 0; i < orig.size(); ++i)
                ASSERT_EQ(batched[i], alone[i]) << w << "x" << h << (forward ? " forward" : " inverse") << " at " << i;
        }
    }
}

TEST(Wavelet, BandsTileThePlaneAndEnergiesMatchImpulses) {
    const int w = 256, h = 192, levels = wavelet_levels(w, h);
    EXPECT_EQ(levels, 4);  // 192 rows: 96, 48, 24, 12, and a fifth level would leave 6 < 8
    std::vector<int> cover(size_t(w) * h, 0);
    for (int b = 0; b < band_count(levels); ++b) {
        const BandRect r = band_rect(w, h, levels, b);
        for (int y = r.y0; y < r.y0 + r.h; ++y)
            for (int x = r.x0; x < r.x0 + r.w; ++x) ++cover[size_t(y) * w + x];
        // A unit coefficient in the band's middle: its image's energy.
        std::vector<float> v(size_t(w) * h, 0.0f);
        v[size_t(r.y0 + r.h / 2) * w + r.x0 + r.w / 2] = 1.0f;
        inverse_dwt97(v.data(), w, h, levels);
        double e = 0;
        for (float x : v) e += double(x) * x;
        EXPECT_NEAR(e, band_energy(levels, b), 0.01 * band_energy(levels, b)) << "band " << b;
    }
    for (int c : cover) ASSERT_EQ(c, 1);
    EXPECT_EQ(wavelet_levels(7, 500), 0);
    EXPECT_EQ(wavelet_levels(4096, 4096), kMaxWaveletLevels);
}

TEST(Texture, FinerStepsGiveSmallerErrorsAndLargerLayers) {
    const int w = 96, h = 80, channels = 2;
    const std::vector<float> residual = noise_planes(w, h, channels, 3);
    const TextureCoefficients t = analyse_texture(residual, w, h, channels);
    double last_error = 1e9;
    size_t last_size = 0;
    for (int code : {2000, 1920, 1840, 1760}) {
        std::vector<uint8_t> bytes;
        const size_t n = encode_texture(t, {code, code}, kTextureVersion, bytes);
        EXPECT_EQ(n, bytes.size());
        std::vector<float> decoded(residual.size(), 0.0f);
        Status s = decode_texture(bytes.data(), bytes.size(), kTextureVersion, w, h, channels, decoded.data());
        ASSERT_TRUE(s) << s.message;
        const double e = rms(decoded, residual);
        EXPECT_LT(e, last_error) << code;
        EXPECT_GT(n, last_size) << code;
        // The error of a uniform quantiser of this step, and less.
        EXPECT_LT(e, double(texture_step(code))) << code;
        last_error = e;
        last_size = n;
    }
    EXPECT_LT(last_error, 0.35 * double(texture_step(1760)));
}

TEST(Texture, ChannelsWithoutStepsAreLeftAlone) {
    const int w = 40, h = 30;
    const std::vector<float> residual = noise_planes(w, h, 3, 5);
    const TextureCoefficients t = analyse_texture(residual, w, h, 3);
    std::vector<uint8_t> bytes;
    encode_texture(t, {1800, 0, 1800}, kTextureVersion, bytes);
    std::vector<float> planes(residual.size(), 0.25f);
    ASSERT_TRUE(decode_texture(bytes.data(), bytes.size(), kTextureVersion, w, h, 3, planes.data()));
    for (size_t i = size_t(w) * h; i < size_t(2 * w * h); ++i) ASSERT_EQ(planes[i], 0.25f);
    EXPECT_GT(std::fabs(planes[0] - 0.25f), 0.0f);
}

TEST(Texture, HostileLayersAreErrorsNeverCrashes) {
    const int w = 48, h = 40;
    const std::vector<float> residual = noise_planes(w, h, 1, 9);
    std::vector<uint8_t> bytes;
    encode_texture(analyse_texture(residual, w, h, 1), {1800}, kTextureVersion, bytes);
    std::vector<float> planes(residual.size());
    // Every cut: a clear error (the coded stream needs all its bytes) or,
    // for cuts in the range coder's last flushed bytes, a decode.
    int errors = 0;
    for (size_t n = 0; n < bytes.size(); ++n) {
        const Status s = decode_texture(bytes.data(), n, kTextureVersion, w, h, 1, planes.data());
        if (!s) {
            ++errors;
            EXPECT_NE(s.message.find("texture layer"), std::string::npos) << s.message;
        }
    }
    EXPECT_GE(errors, int(bytes.size()) - 4);
    // A step past the largest.
    std::vector<uint8_t> bad = {80};
    ByteWriter(bad).varint(uint64_t(kMaxTextureStep + 1));
    EXPECT_FALSE(decode_texture(bad.data(), bad.size(), kTextureVersion, w, h, 1, planes.data()));
    // Random and flipped bytes: errors or some decode, never a crash or a
    // non-finite value.
    std::mt19937 rng(11);
    for (int trial = 0; trial < 300; ++trial) {
        std::vector<uint8_t> f = bytes;
        if (trial < 150) {
            f[rng() % f.size()] ^= uint8_t(1u << (rng() % 8));
        } else {
            for (size_t i = 2; i < f.size(); ++i) f[i] = uint8_t(rng());
        }
        std::fill(planes.begin(), planes.end(), 0.0f);
        if (decode_texture(f.data(), f.size(), kTextureVersion, w, h, 1, planes.data())) {
            for (float v : planes) ASSERT_TRUE(std::isfinite(v));
        }
    }
}

TEST(Texture, SpatialLayersKeepEverySampleWithinItsDeadZone) {
    // No transform: each decoded sample is its residual quantised alone, so
    // its error is at most the dead zone's (1 - 0.34 of a step), at every
    // step and in every channel, and a finer step costs more bytes.
    const int w = 53, h = 37, channels = 3;
    const std::vector<float> residual = noise_planes(w, h, channels, 21);
    const TextureCoefficients t = analyse_texture(residual, w, h, channels, TextureTransform::Spatial);
    EXPECT_EQ(t.levels, 0);
    size_t last_size = 0;
    for (int code : {1900, 1800, 1700}) {
        std::vector<uint8_t> bytes;
        const size_t n = encode_texture(t, {code, code + 19, code}, kTextureTransformVersion, bytes);
        ASSERT_EQ(bytes[0], uint8_t(TextureTransform::Spatial));
        std::vector<float> decoded(residual.size(), 0.0f);
        const Status s = decode_texture(bytes.data(), bytes.size(), kTextureTransformVersion, w, h, channels,
                                        decoded.data());
        ASSERT_TRUE(s) << s.message;
        for (int c = 0; c < channels; ++c) {
            const double step = double(texture_step(c == 1 ? code + 19 : code));
            for (size_t i = size_t(c) * w * h; i < size_t(c + 1) * w * h; ++i)
                ASSERT_LE(std::fabs(double(decoded[i]) - double(residual[i])), 0.67 * step) << code << " " << i;
        }
        EXPECT_GT(n, last_size) << code;
        last_size = n;
    }
}

TEST(Texture, SpatialLayersCodeOnePixelLinesInFewerBytesThanTheWavelet) {
    // What the transform is for: a flat drawing's residual is one pixel wide
    // along its edges. At the spatial layer's error, the wavelet's smallest
    // layer is three times as large at least (six here).
    const int w = 96, h = 80;
    std::vector<float> residual(size_t(w) * h, 0.0f);
    for (int i = 0; i < 70; ++i) {
        residual[size_t(5 + i) * w + size_t(10 + i)] = 0.3f;   // a diagonal
        residual[size_t(40) * w + size_t(12 + i)] = -0.25f;    // a row
        residual[size_t(5 + i) * w + size_t(85 - i / 3)] = 0.2f;  // a steep side
    }
    std::vector<uint8_t> spatial;
    encode_texture(analyse_texture(residual, w, h, 1, TextureTransform::Spatial), {1750}, kTextureTransformVersion,
                   spatial);
    std::vector<float> planes(residual.size(), 0.0f);
    ASSERT_TRUE(decode_texture(spatial.data(), spatial.size(), kTextureTransformVersion, w, h, 1, planes.data()));
    const double spatial_error = rms(planes, residual);
    const TextureCoefficients wavelet = analyse_texture(residual, w, h, 1, TextureTransform::Wavelet);
    size_t smallest = 0;
    for (int code = 1400; code <= 2000; code += 4) {
        std::vector<uint8_t> bytes;
        encode_texture(wavelet, {code}, kTextureVersion, bytes);
        std::fill(planes.begin(), planes.end(), 0.0f);
        ASSERT_TRUE(decode_texture(bytes.data(), bytes.size(), kTextureVersion, w, h, 1, planes.data()));
        if (rms(planes, residual) <= spatial_error) smallest = bytes.size();
    }
    ASSERT_GT(smallest, 0u);
    EXPECT_GT(double(smallest), 3.0 * double(spatial.size())) << spatial.size() << " spatial bytes";
}

TEST(Texture, VersionFourteenLayersNameTheirTransform) {
    const int w = 40, h = 30;
    const std::vector<float> residual = noise_planes(w, h, 1, 4);
    const TextureCoefficients wavelet = analyse_texture(residual, w, h, 1);
    const TextureCoefficients spatial = analyse_texture(residual, w, h, 1, TextureTransform::Spatial);
    // The spatial transform needs version 14.
    std::vector<uint8_t> bytes;
    EXPECT_THROW(encode_texture(spatial, {1800}, kTextureTransformVersion - 1, bytes), std::invalid_argument);
    // A version 14 wavelet layer is the version 12 layer after its byte 0,
    // and decodes the same.
    std::vector<uint8_t> v12, v14;
    encode_texture(wavelet, {1800}, kTextureVersion, v12);
    encode_texture(wavelet, {1800}, kTextureTransformVersion, v14);
    ASSERT_EQ(v14.size(), v12.size() + 1);
    EXPECT_EQ(v14[0], 0);
    EXPECT_TRUE(std::equal(v12.begin(), v12.end(), v14.begin() + 1));
    std::vector<float> a(residual.size(), 0.0f), b(residual.size(), 0.0f);
    ASSERT_TRUE(decode_texture(v12.data(), v12.size(), kTextureVersion, w, h, 1, a.data()));
    ASSERT_TRUE(decode_texture(v14.data(), v14.size(), kTextureTransformVersion, w, h, 1, b.data()));
    EXPECT_EQ(a, b);
    // An unknown transform, or a layer that ends after its transform: errors.
    for (const std::vector<uint8_t>& bad : {std::vector<uint8_t>{2, 72, 0}, std::vector<uint8_t>{1}}) {
        const Status s = decode_texture(bad.data(), bad.size(), kTextureTransformVersion, w, h, 1, a.data());
        EXPECT_FALSE(s);
        EXPECT_NE(s.message.find("texture layer"), std::string::npos) << s.message;
    }
}

TEST(Texture, HostileSpatialLayersAreErrorsNeverCrashes) {
    const int w = 48, h = 40;
    const std::vector<float> residual = noise_planes(w, h, 3, 12);
    std::vector<uint8_t> bytes;
    encode_texture(analyse_texture(residual, w, h, 3, TextureTransform::Spatial), {1800, 1819, 1800},
                   kTextureTransformVersion, bytes);
    std::vector<float> planes(residual.size());
    int errors = 0;
    for (size_t n = 0; n < bytes.size(); ++n) {
        const Status s = decode_texture(bytes.data(), n, kTextureTransformVersion, w, h, 3, planes.data());
        errors += !s;
    }
    EXPECT_GE(errors, int(bytes.size()) - 4);
    std::mt19937 rng(13);
    for (int trial = 0; trial < 300; ++trial) {
        std::vector<uint8_t> f = bytes;
        if (trial < 150) {
            f[rng() % f.size()] ^= uint8_t(1u << (rng() % 8));
        } else {
            for (size_t i = 3; i < f.size(); ++i) f[i] = uint8_t(rng());
        }
        std::fill(planes.begin(), planes.end(), 0.0f);
        if (decode_texture(f.data(), f.size(), kTextureTransformVersion, w, h, 3, planes.data())) {
            for (float v : planes) ASSERT_TRUE(std::isfinite(v));
        }
    }
}

TEST(Texture, ResampledLayersAreBoxMeansOrInterpolated) {
    const int w = 9, h = 7;
    std::vector<float> src(size_t(w) * h);
    for (size_t i = 0; i < src.size(); ++i) src[i] = float(i);
    // 9 -> 3 columns: centres 0.5, 1.5, 2.5 in [0, 3]; 3.5 .. 5.5; 6.5 .. 8.5.
    std::vector<float> dst(size_t(3) * 7, 1.0f);
    add_resampled(src.data(), w, h, 1, 3, 7, dst.data());
    EXPECT_FLOAT_EQ(dst[0], 1.0f + 1.0f);  // mean of 0, 1, 2, plus what was there
    EXPECT_FLOAT_EQ(dst[3 * 6 + 2], 1.0f + float(6 * 9 + 7));
    // Larger: the corners keep their values, the rest interpolates between them.
    std::vector<float> big(size_t(18) * 14, 0.0f);
    add_resampled(src.data(), w, h, 1, 18, 14, big.data());
    EXPECT_FLOAT_EQ(big[0], 0.0f);
    EXPECT_FLOAT_EQ(big.back(), float(w * h - 1));
    for (float v : big) EXPECT_TRUE(v >= 0.0f && v <= float(w * h - 1));
}

TEST(Container, TextureChunksOnlyFromVersionTwelveAndOnce) {
    Header h;
    h.width = 40;
    h.height = 30;
    h.channels = 1;
    h.version = kVersion;
    std::vector<uint8_t> file;
    write_container(h, {}, {}, {1, 2, 3}, file);
    const std::vector<uint8_t> with = with_texture_chunk(file, {80, 0});
    Container c;
    ASSERT_TRUE(parse_container(with.data(), with.size(), c));
    ASSERT_TRUE(c.texture != nullptr);
    EXPECT_EQ(c.texture_size, 2u);
    EXPECT_EQ(c.payload_size, 3u);
    // Twice: refused.
    const std::vector<uint8_t> twice = with_texture_chunk(with, {80, 0});
    EXPECT_FALSE(parse_container(twice.data(), twice.size(), c));
    // In a version 11 file: refused (the header rewritten to 11, its CRC again).
    std::vector<uint8_t> old = with;
    old[4] = 11;
    ByteReader r(old.data(), old.size());
    r.pos = 5;
    r.varint();
    r.varint();
    const size_t header_end = r.pos + 2;
    const uint32_t crc = crc32(old.data(), header_end);
    for (int i = 0; i < 4; ++i) old[header_end + size_t(i)] = uint8_t(crc >> (8 * i));
    Status s = parse_container(old.data(), old.size(), c);
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("texture"), std::string::npos) << s.message;
}

TEST(Codec, TexturedImagesGetTheLayerUnderARate) {
    const Image img = textured_image(128, 96);
    EncodeInput in;
    in.image = &img;
    EncodeParams p;
    p.target_bpp = 0.8;
    p.effort = 1;
    std::vector<uint8_t> with, without;
    EncodeStats st;
    ASSERT_TRUE(encode(in, p, with, &st));
    p.texture = false;
    ASSERT_TRUE(encode(in, p, without));
    EXPECT_LE(with.size(), size_t(0.8 * 128 * 96 / 8));
    Container c;
    ASSERT_TRUE(parse_container(with.data(), with.size(), c));
    ASSERT_TRUE(c.texture != nullptr) << "the layer pays on texture";
    EXPECT_EQ(st.texture_bits, c.texture_size * 8);
    ASSERT_TRUE(parse_container(without.data(), without.size(), c));
    EXPECT_TRUE(c.texture == nullptr);
    Image a, b;
    FileInfo info;
    ASSERT_TRUE(decode(with.data(), with.size(), a, info));
    EXPECT_EQ(info.version, int(kWriteVersion));
    ASSERT_TRUE(decode(without.data(), without.size(), b, info));
    const double pa = psnr_8bit(a, img), pb = psnr_8bit(b, img);
    EXPECT_GT(pa, pb + 1.0);
    EXPECT_NEAR(pa, st.psnr, 0.05) << "the stats report the decode";
    // Half size: the box mean of the full decode, texture included.
    ParsedFilePtr f;
    ASSERT_TRUE(parse(with.data(), with.size(), f));
    Image half;
    ASSERT_TRUE(render_resampled(*f, 64, 48, half));
    double worst = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
            double m = 0;
            for (int k = 0; k < 4; ++k) m += a.plane(0)[size_t(2 * y + k / 2) * 128 + 2 * x + k % 2];
            worst = std::max(worst, std::fabs(m / 4 - half.plane(0)[size_t(y) * 64 + x]));
        }
    EXPECT_LT(worst, 2e-3);
    // Twice the size: box-filtered back, near the full decode (the
    // spline's means and the layer interpolated).
    Image big;
    ASSERT_TRUE(render_resampled(*f, 256, 192, big));
    Image back;
    back.resize(128, 96, 1);
    for (int y = 0; y < 96; ++y)
        for (int x = 0; x < 128; ++x) {
            double m = 0;
            for (int k = 0; k < 4; ++k) m += big.plane(0)[size_t(2 * y + k / 2) * 256 + 2 * x + k % 2];
            back.plane(0)[size_t(y) * 128 + x] = float(m / 4);
        }
    EXPECT_GT(psnr(back, a), 30.0);
}

TEST(Codec, FlatDrawingsKeepTheMeshAlone) {
    // Two flat regions: the mesh is exact or near it; no layer pays.
    const Image img = make_image(96, 64, 1, [](int x, int y, int) { return x + y < 80 ? 0.2f : 0.9f; });
    EncodeInput in;
    in.image = &img;
    EncodeParams p;
    p.target_bpp = 0.3;
    p.effort = 1;
    std::vector<uint8_t> file;
    ASSERT_TRUE(encode(in, p, file));
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    EXPECT_TRUE(c.texture == nullptr);
}

TEST(Container, VersionTwelveTextureFilesDecodeAsRecorded) {
    // Written by the first version 12 encoder through oiiotool (a 64 x 64
    // crop of logo's red channel at 1 bpp, effort 2: the winning mesh on 70 %
    // of the budget, 166 vertices, and a texture layer over it); the
    // recorded pixels are its decode, 8-bit. Guards the wavelet, the
    // coefficient coder's contexts and the layer's addition to the spline.
    const std::vector<uint8_t> file = read_testimage("v12_logo64.gtri");
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    ASSERT_TRUE(c.texture != nullptr);
    expect_decodes_as_recorded("v12_logo64.gtri", "v12_logo64_decoded.pgm", 12, false);
}

TEST(Container, VersionFourteenSpatialTextureFilesDecodeAsRecorded) {
    // Written by the first version 14 encoder through oiiotool (a 64 x 64
    // crop of pic5's red channel at 1 bpp, effort 2: the winning mesh on 70 %
    // of the budget and a spatial texture layer over it, 148 bytes); the
    // recorded pixels are its decode, 8-bit. Guards the transform byte, the
    // spatial layer's one band and its levels added as they are.
    const std::vector<uint8_t> file = read_testimage("v14_pic5crop64.gtri");
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    ASSERT_TRUE(c.texture != nullptr);
    EXPECT_EQ(c.texture[0], uint8_t(TextureTransform::Spatial));
    expect_decodes_as_recorded("v14_pic5crop64.gtri", "v14_pic5crop64_decoded.pgm", 14, false);
}

TEST(Codec, AFlatDrawingsResidualIsCodedSpatially) {
    // pic5's polygons at the default rate, effort 2: the residual the mesh
    // leaves is the anti-aliased pixels along the sides, and the spatial
    // layer wins over the wavelet's: the file is version 14, its layer
    // spatial, and what the encoder reports is what the file decodes to.
    Image full;
    ASSERT_TRUE(load_test_image("pic5.png", full));
    const Image img = crop(full, 150, 100, 96, 72);
    EncodeInput in;
    in.image = &img;
    EncodeParams p;
    p.effort = 2;
    std::vector<uint8_t> file;
    EncodeStats stats;
    ASSERT_TRUE(encode(in, p, file, &stats));
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    EXPECT_EQ(c.header.version, kTextureTransformVersion);
    ASSERT_TRUE(c.texture != nullptr);
    EXPECT_EQ(texture_transform(c.texture, c.texture_size, c.header.version), TextureTransform::Spatial);
    EXPECT_NEAR(stats.psnr, file_psnr(file, in), 1e-9);
    EXPECT_EQ(stats.texture_bits, c.texture_size * 8);
}

TEST(Texture, TheLayerTakesTheFinestStepThatFits) {
    // add_texture_layer's search: the file within the budget, and the next
    // finer step's layer would not have been.
    const Image img = textured_image(96, 80);
    EncodeInput in;
    in.image = &img;
    EncodeParams p;
    p.mesh = MeshMode::Adaptive;
    p.vertices = 4;
    p.effort = 1;
    p.texture = false;
    std::vector<uint8_t> mesh_file;
    ASSERT_TRUE(encode(in, p, mesh_file));
    for (size_t budget : {size_t(300), size_t(700), size_t(1500), size_t(4000)}) {
        TextureTrial t;
        ASSERT_TRUE(add_texture_layer(mesh_file, in, budget, TextureTransform::Wavelet, t)) << budget;
        EXPECT_LE(t.file.size(), budget);
        Container c;
        ASSERT_TRUE(parse_container(t.file.data(), t.file.size(), c));
        ASSERT_TRUE(c.texture != nullptr);
        ByteReader r(c.texture, c.texture_size);
        r.u8();
        const int code = int(r.varint());
        ASSERT_GT(code, 1);
        // The same residual one code finer: too large for the room.
        Image base;
        FileInfo info;
        ASSERT_TRUE(decode(mesh_file.data(), mesh_file.size(), base, info));
        std::vector<float> residual(img.data.size());
        for (size_t i = 0; i < residual.size(); ++i) residual[i] = img.data[i] - base.data[i];
        std::vector<uint8_t> finer;
        const size_t n = encode_texture(analyse_texture(residual, 96, 80, 1), {code - 1}, kTextureVersion, finer);
        EXPECT_GT(mesh_file.size() + 1 + varint_size(n) + n + 4, budget) << budget;
        EXPECT_GT(t.psnr, file_psnr(mesh_file, in));
    }
}

TEST(Codec, UnderAQualityTheLayerGivesASmallerFileInTheWindow) {
    const Image img = textured_image(128, 96);
    EncodeInput in;
    in.image = &img;
    for (int q : {40, 60}) {
        EncodeParams p;
        p.quality = q;
        p.effort = 1;
        std::vector<uint8_t> with, without;
        EncodeStats st;
        ASSERT_TRUE(encode(in, p, with, &st));
        p.texture = false;
        ASSERT_TRUE(encode(in, p, without));
        EXPECT_LT(with.size(), without.size()) << "Q " << q;
        EXPECT_GT(st.texture_bits, 0u) << "Q " << q;
        Image out;
        FileInfo info;
        ASSERT_TRUE(decode(with.data(), with.size(), out, info));
        const double got = psnr_8bit(out, img);
        EXPECT_GE(got, quality_psnr(q)) << "Q " << q;
        EXPECT_LT(got, quality_psnr(q + 1)) << "Q " << q;
    }
}
