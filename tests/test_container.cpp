#include <gtest/gtest.h>

#include "format/container.h"
#include "common/byte_io.h"
#include "common/crc32.h"
#include "format/metadata.h"
#include "format/text_coder.h"
#include "gtri/codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "test_util.h"

using namespace gtri;

static std::vector<MetaItem> sample_metadata() {
    MetaItem s{"Software", "string", MetaType::String, {}, {}, {"gtri test"}, {}};
    MetaItem i{"Orientation", "int", MetaType::Int32, {1}, {}, {}, {}};
    MetaItem f{"worldtocamera", "matrix", MetaType::Float32, {}, std::vector<float>(16, 0.5f), {}, {}};
    MetaItem icc{"ICCProfile", "uint8[5]", MetaType::Bytes, {}, {}, {}, {1, 2, 3, 250, 0}};
    return {s, i, f, icc};
}

TEST(Crc32, KnownVector) {
    const char* s = "123456789";
    EXPECT_EQ(crc32(reinterpret_cast<const uint8_t*>(s), 9), 0xCBF43926u);
}

TEST(Container, RoundTripWithMetadataAndNames) {
    Header h;
    h.width = 640;
    h.height = 3;
    h.channels = 3;
    h.pixel_type = PixelType::Half;
    h.flags = kFlagCustomNames;
    std::vector<std::string> names = {"X", "Y", "Z"};
    std::vector<uint8_t> payload = {9, 8, 7, 6, 5};
    std::vector<uint8_t> file;
    write_container(h, names, sample_metadata(), payload, file);
    Container c;
    Status s = parse_container(file.data(), file.size(), c);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(c.header.width, 640u);
    EXPECT_EQ(c.header.height, 3u);
    EXPECT_EQ(c.header.channels, 3);
    EXPECT_EQ(c.header.pixel_type, PixelType::Half);
    EXPECT_EQ(c.channel_names, names);
    EXPECT_EQ(c.metadata, sample_metadata());
    ASSERT_EQ(c.payload_size, payload.size());
    EXPECT_EQ(std::vector<uint8_t>(c.payload, c.payload + c.payload_size), payload);
}

TEST(Container, FixedOverheadIsSmall) {
    Header h;
    h.width = 512;
    h.height = 512;
    h.channels = 4;
    std::vector<uint8_t> payload(1600, 0x55), file;
    write_container(h, {}, {}, payload, file);
    EXPECT_LE(file.size() - payload.size(), 40u);
}

TEST(Container, EveryFlippedByteIsCaught) {
    Header h;
    h.width = 17;
    h.height = 9;
    h.channels = 2;
    std::vector<uint8_t> payload(40), file;
    for (size_t i = 0; i < payload.size(); ++i) payload[i] = uint8_t(i * 13);
    write_container(h, {}, sample_metadata(), payload, file);
    for (size_t i = 0; i < file.size(); ++i) {
        std::vector<uint8_t> bad = file;
        bad[i] ^= 0x10;
        Container c;
        Status s = parse_container(bad.data(), bad.size(), c);
        EXPECT_FALSE(s) << "flip at byte " << i << " not caught";
        EXPECT_FALSE(s.message.empty());
    }
}

TEST(Container, EveryTruncationIsReported) {
    Header h;
    h.width = 100;
    h.height = 100;
    h.channels = 1;
    std::vector<uint8_t> payload(30, 1), file;
    write_container(h, {}, sample_metadata(), payload, file);
    for (size_t n = 0; n < file.size(); ++n) {
        Container c;
        Status s = parse_container(file.data(), n, c);
        ASSERT_FALSE(s) << "truncation to " << n << " bytes accepted";
        EXPECT_NE(s.message.find("gtri"), std::string::npos) << s.message;
    }
}

TEST(Container, RejectsWrongMagicVersionAndHugeSizes) {
    Header h;
    h.width = 10;
    h.height = 10;
    h.channels = 1;
    std::vector<uint8_t> file;
    write_container(h, {}, {}, {1, 2, 3}, file);
    Container c;
    std::vector<uint8_t> bad = file;
    bad[0] = 'X';
    EXPECT_NE(parse_container(bad.data(), bad.size(), c).message.find("magic"), std::string::npos);
    bad = file;
    bad[4] = 99;
    EXPECT_NE(parse_container(bad.data(), bad.size(), c).message.find("version"), std::string::npos);
    h.width = 1u << 20;
    file.clear();
    write_container(h, {}, {}, {1}, file);
    EXPECT_NE(parse_container(file.data(), file.size(), c).message.find("limit"), std::string::npos);
}

TEST(Container, SmallFilesCannotDeclareHugeImages) {
    // Writers pad: the file of a 4000x3000 image with a 3-byte payload still
    // has one byte per kPixelsPerFileByte pixels, and parses.
    Header h;
    h.width = 4000;
    h.height = 3000;
    h.channels = 1;
    std::vector<uint8_t> file;
    write_container(h, {}, {}, {1, 2, 3}, file);
    EXPECT_GE(file.size(), min_file_bytes(uint64_t(h.width) * h.height, 1));
    EXPECT_LE(file.size(), min_file_bytes(uint64_t(h.width) * h.height, 1) + 8);
    Container c;
    Status s = parse_container(file.data(), file.size(), c);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(c.payload_size, 3u);
    // The same header without the padding: a 16384x16384 image in 20 bytes.
    std::vector<uint8_t> hostile = {'G', 'T', 'R', 'I', kVersion, 0x80, 0x80, 0x01, 0x80, 0x80, 0x01, 0, 0};
    uint32_t crc = crc32(hostile.data(), hostile.size());
    for (int i = 0; i < 4; ++i) hostile.push_back(uint8_t(crc >> (8 * i)));
    std::vector<uint8_t> chunk = {'P', 1, 7};
    uint32_t ccrc = crc32(chunk.data(), 1);
    ccrc = crc32(chunk.data() + 2, 1, ccrc);
    hostile.insert(hostile.end(), chunk.begin(), chunk.end());
    for (int i = 0; i < 4; ++i) hostile.push_back(uint8_t(ccrc >> (8 * i)));
    s = parse_container(hostile.data(), hostile.size(), c);
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("cannot hold a 16384x16384 image"), std::string::npos) << s.message;
}

TEST(Container, HostileMetadataCountsAreRejectedBeforeAllocation) {
    for (int version : {7, 8, 10}) {
        std::vector<uint8_t> body = {0xFF, 0xFF, 0xFF, 0xFF, 0x0F};  // 2^32-1 items
        if (version == 10) body.insert(body.begin(), 0);           // (the compact layout)
        std::vector<MetaItem> items;
        EXPECT_FALSE(parse_metadata(body.data(), body.size(), version, items));
    }
    // One item claiming a 2^40-element byte array (verbose, then compact form).
    std::vector<MetaItem> items;
    std::vector<uint8_t> body7 = {1, 1, 'a', 0, 4, 0x80, 0x80, 0x80, 0x80, 0x80, 0x20};
    EXPECT_FALSE(parse_metadata(body7.data(), body7.size(), 7, items));
    std::vector<uint8_t> body8 = {1, 0, 1, 'a', 4, 0x80, 0x80, 0x80, 0x80, 0x80, 0x20, 0, 0};
    EXPECT_FALSE(parse_metadata(body8.data(), body8.size(), 8, items));
}

// The compact form (version 8) gives back exactly the items of the verbose
// one, in fewer bytes: well-known names as indices, implied hints left out,
// small integers as varints, a string that ends like an earlier one as a reference.
TEST(Container, CompactMetadataRoundTripsExactlyAndIsSmaller) {
    std::vector<MetaItem> items = sample_metadata();
    const std::string software = "OpenImageIO 2.4.7.1 : oiiotool in.png --attrib gtri:bpp 0.05 -o out.gtri";
    items[0].strings = {software};
    items.push_back({"Exif:ImageHistory", "string", MetaType::String, {}, {}, {software.substr(22)}, {}});
    // (And the other way round: a longer string after the one it ends with.)
    items.push_back({"my:longer", "string", MetaType::String, {}, {}, {"more: " + software}, {}});
    items.push_back({"XResolution", "float", MetaType::Float32, {}, {72.0f}, {}, {}});
    items.push_back({"ResolutionUnit", "string", MetaType::String, {}, {}, {"inch"}, {}});
    items.push_back({"my:ints", "int[3]", MetaType::Int32, {-1, 0, 2147483647}, {}, {}, {}});
    items.push_back({"my:uint", "uint", MetaType::Int32, {7}, {}, {}, {}});  // a hint of its own
    items.push_back({"my:empty", "", MetaType::String, {}, {}, {""}, {}});
    items.push_back({"my:pair", "string[2]", MetaType::String, {}, {}, {"inch", "ch"}, {}});
    std::vector<uint8_t> verbose, compact;
    write_metadata(items, 7, verbose);
    write_metadata(items, 8, compact);
    for (auto [version, body] : {std::make_pair(7, verbose), std::make_pair(8, compact)}) {
        std::vector<MetaItem> back;
        Status s = parse_metadata(body.data(), body.size(), version, back);
        ASSERT_TRUE(s) << s.message;
        EXPECT_EQ(back, items) << "version " << version;
    }
    EXPECT_LT(compact.size() + 200, verbose.size()) << compact.size() << " against " << verbose.size();
    // Every cut and every flipped byte is an error or a different set of
    // items, never a crash (the container's CRC catches the rest).
    for (size_t n = 0; n < compact.size(); ++n) {
        std::vector<MetaItem> back;
        EXPECT_FALSE(parse_metadata(compact.data(), n, 8, back)) << "cut at " << n;
    }
    for (size_t i = 0; i < compact.size(); ++i)
        for (uint8_t bit : {0x01, 0x10, 0x80}) {
            std::vector<uint8_t> bad = compact;
            bad[i] ^= bit;
            std::vector<MetaItem> back;
            if (parse_metadata(bad.data(), bad.size(), 8, back)) {
                EXPECT_NE(back, items) << "byte " << i;
            }
        }
}

// A string reference must name an earlier string item and an offset inside it.
TEST(Container, CompactMetadataRejectsBadStringReferences) {
    std::vector<MetaItem> back;
    // Item 0 refers to itself; then an item that refers to item 0 past its end.
    const std::vector<uint8_t> self = {1, 0, 1, 'a', 0x13, 0, 0, 0};
    EXPECT_FALSE(parse_metadata(self.data(), self.size(), 8, back));
    const std::vector<uint8_t> past = {2, 0, 1, 'a', 3, 1, 2, 'x', 'y', 0, 1, 'b', 0x13, 0, 3, 0};
    EXPECT_FALSE(parse_metadata(past.data(), past.size(), 8, back));
    const std::vector<uint8_t> fine = {2, 0, 1, 'a', 3, 1, 2, 'x', 'y', 0, 1, 'b', 0x13, 0, 1, 2, 'z', 'z'};
    ASSERT_TRUE(parse_metadata(fine.data(), fine.size(), 8, back));
    EXPECT_EQ(back[1].strings, std::vector<std::string>{"zzy"});
    EXPECT_EQ(back[1].type_hint, "string");
}

// What oiiotool and a PNG bring along: the metadata of a plain conversion.
static std::vector<MetaItem> oiiotool_metadata() {
    const std::string history = "oiiotool /home/alice/drawings/chart.png --attrib gtri:bpp 0.05 -o chart.gtri";
    return {
        {"oiio:ColorSpace", "string", MetaType::String, {}, {}, {"sRGB"}, {}},
        {"ResolutionUnit", "string", MetaType::String, {}, {}, {"inch"}, {}},
        {"XResolution", "float", MetaType::Float32, {}, {71.9836f}, {}, {}},
        {"YResolution", "float", MetaType::Float32, {}, {71.9836f}, {}, {}},
        {"Exif:ImageHistory", "string", MetaType::String, {}, {}, {history}, {}},
        {"Software", "string", MetaType::String, {}, {}, {"OpenImageIO 2.4.7.1 : " + history}, {}},
    };
}

// Version 10 range-codes the items: they come back exactly, in far fewer
// bytes than the compact form where the strings are text.
TEST(Container, CodedMetadataRoundTripsExactlyAndIsSmaller) {
    std::vector<MetaItem> items = oiiotool_metadata();
    for (const MetaItem& m : sample_metadata()) items.push_back(m);
    items.push_back({"my:ints", "int[3]", MetaType::Int32, {-1, 0, 2147483647}, {}, {}, {}});
    items.push_back({"my:uint", "uint", MetaType::Int32, {7}, {}, {}, {}});
    items.push_back({"my:empty", "", MetaType::String, {}, {}, {""}, {}});
    items.push_back({"my:pair", "string[2]", MetaType::String, {}, {}, {"inch", "ch"}, {}});
    items.push_back({"my:none", "string[0]", MetaType::String, {}, {}, {}, {}});
    items.push_back({"my:same", "string[2]", MetaType::String, {}, {}, {"inch", "ch"}, {}});
    items.push_back({"my:nan", "float", MetaType::Float32, {}, {-0.0f}, {}, {}});
    std::vector<uint8_t> compact, coded;
    write_metadata(items, 8, compact);
    write_metadata(items, 10, coded);
    ASSERT_FALSE(coded.empty());
    EXPECT_EQ(coded[0], 1) << "the coded layout";
    std::vector<MetaItem> back;
    Status s = parse_metadata(coded.data(), coded.size(), 10, back);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(back, items);
    // (Measured: 77 coded bytes against 197 compact ones.)
    EXPECT_LT(2 * coded.size(), compact.size()) << coded.size() << " against " << compact.size();

    // The command line, the bytes that cost a plain oiiotool conversion its
    // quality at low rates: at most 4 bits a character on top of the rest
    // (measured: 3.7, the path and file names new to the model).
    std::vector<uint8_t> without;
    write_metadata(std::vector<MetaItem>(items.begin(), items.begin() + 4), 10, without);
    std::vector<uint8_t> four_plus_history;
    write_metadata(std::vector<MetaItem>(items.begin(), items.begin() + 6), 10, four_plus_history);
    EXPECT_LT(8 * (four_plus_history.size() - without.size()), 4 * items[4].strings[0].size())
        << four_plus_history.size() << " against " << without.size();

    // Every cut is an error or exactly the items (a range coder's last bytes
    // may not be needed); a flipped byte is an error or other items, never a crash.
    for (size_t n = 0; n < coded.size(); ++n) {
        std::vector<MetaItem> cut;
        if (parse_metadata(coded.data(), n, 10, cut)) {
            EXPECT_EQ(cut, items) << "cut at " << n;
        }
    }
    for (size_t i = 0; i < coded.size(); ++i)
        for (uint8_t bit : {0x01, 0x10, 0x80}) {
            std::vector<uint8_t> bad = coded;
            bad[i] ^= bit;
            std::vector<MetaItem> other;
            (void)parse_metadata(bad.data(), bad.size(), 10, other);
        }
}

// Where the coded layout would not be smaller (random bytes), version 10
// writes the compact bytes behind a layout byte of 0.
TEST(Container, CodedMetadataFallsBackToCompactForRandomBytes) {
    std::mt19937 rng(7);
    MetaItem icc{"ICCProfile", "uint8[3000]", MetaType::Bytes, {}, {}, {}, std::vector<uint8_t>(3000)};
    for (uint8_t& b : icc.bytes) b = uint8_t(rng());
    std::vector<uint8_t> body;
    write_metadata({icc}, 10, body);
    ASSERT_FALSE(body.empty());
    EXPECT_EQ(body[0], 0);
    std::vector<uint8_t> compact;
    write_metadata({icc}, 8, compact);
    EXPECT_EQ(body.size(), compact.size() + 1);
    std::vector<MetaItem> back;
    ASSERT_TRUE(parse_metadata(body.data(), body.size(), 10, back));
    EXPECT_EQ(back, std::vector<MetaItem>{icc});
    const std::vector<uint8_t> unknown_layout = {2, 0};
    EXPECT_FALSE(parse_metadata(unknown_layout.data(), unknown_layout.size(), 10, back));
    EXPECT_FALSE(parse_metadata(nullptr, 0, 10, back));
}

// A few coded bytes can stand for megabytes of one repeated letter: the
// reader refuses to expand a body past 256 units a byte (and 64 KiB) before
// it allocates, and the writer never relies on more.
TEST(Container, CodedMetadataExpansionIsBounded) {
    MetaItem big{"Comment", "string", MetaType::String, {}, {}, {std::string(3 << 20, 'a')}, {}};
    std::vector<uint8_t> body = {1};
    write_coded_metadata({big}, body);
    ASSERT_LT(body.size(), size_t(12000));  // (the flags of a long match cost a hundredth of a bit)
    std::vector<MetaItem> back;
    Status s = parse_metadata(body.data(), body.size(), 10, back);
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("corrupt metadata"), std::string::npos) << s.message;
    // The writer keeps such items readable: compact layout.
    std::vector<uint8_t> written;
    write_metadata({big}, 10, written);
    EXPECT_EQ(written[0], 0);
    ASSERT_TRUE(parse_metadata(written.data(), written.size(), 10, back));
    EXPECT_EQ(back[0].strings[0].size(), size_t(3 << 20));
    // More items than a file may hold.
    const MetaItem tiny{"my:a", "int", MetaType::Int32, {1}, {}, {}, {}};
    std::vector<uint8_t> many = {1};
    write_coded_metadata(std::vector<MetaItem>(kMaxMetaItems + 1, tiny), many);
    s = parse_metadata(many.data(), many.size(), 10, back);
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("item count"), std::string::npos) << s.message;
}

// The priming dictionary is part of the format: docs/FORMAT.md quotes it
// byte for byte (one line a line of the fenced block after "Dictionary").
TEST(Container, MetadataDictionaryIsTheOneTheFormatDocumentQuotes) {
    std::ifstream f(std::string(GTRI_TESTIMAGES) + "/../docs/FORMAT.md");
    ASSERT_TRUE(f) << "docs/FORMAT.md";
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string doc = ss.str();
    const size_t head = doc.find("The dictionary, byte for byte");
    ASSERT_NE(head, std::string::npos);
    const size_t open = doc.find("```\n", head);
    ASSERT_NE(open, std::string::npos);
    const size_t close = doc.find("```\n", open + 4);
    ASSERT_NE(close, std::string::npos);
    EXPECT_EQ(doc.substr(open + 4, close - open - 4), std::string(text_model_dictionary()));
}

TEST(Container, VersionTenFilesDecodeAsRecorded) {
    // Written by the first version 10 encoder through oiiotool (the v8 file's
    // crop, settings and attributes): guards the coded metadata chunk,
    // whose items must come back exactly.
    gtri_test::expect_decodes_as_recorded("v10_pic5crop64.gtri", "v10_pic5crop64_decoded.pgm", 10);
    const std::vector<uint8_t> file = gtri_test::read_testimage("v10_pic5crop64.gtri");
    ASSERT_FALSE(file.empty());
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    gtri_test::expect_golden_metadata(c.metadata);
    // Coded, and smaller than the same items compact.
    std::vector<uint8_t> compact, coded;
    write_metadata(c.metadata, 8, compact);
    write_metadata(c.metadata, 10, coded);
    EXPECT_EQ(coded[0], 1);
    EXPECT_LT(coded.size() + 100, compact.size()) << coded.size() << " against " << compact.size();
}

// Version 11 holds up to 64 channels: the count's high bits in the format
// byte's bits 5-7. Earlier versions may not use them, a count's samples are
// bounded, and the file-length floor grows with every four channels.
TEST(Container, ManyChannelsOnlyFromVersionEleven) {
    for (int channels : {5, 8, 9, 36, 64}) {
        Header h;
        h.width = 300;
        h.height = 200;
        h.channels = uint8_t(channels);
        h.version = kVersion;
        std::vector<uint8_t> file;
        write_container(h, {}, {}, {1, 2, 3}, file);
        EXPECT_GE(file.size(), min_file_bytes(uint64_t(300) * 200, channels));
        Container c;
        Status s = parse_container(file.data(), file.size(), c);
        ASSERT_TRUE(s) << channels << ": " << s.message;
        EXPECT_EQ(c.header.channels, channels);
        EXPECT_EQ(c.channel_names.size(), size_t(channels));
        EXPECT_EQ(c.channel_names[4], "channel4");
        // The same bytes under version 10 are an error, before anything else.
        std::vector<uint8_t> old = file;
        old[4] = 10;
        const size_t header_end = 4 + 1 + 2 + 2 + 2;  // magic, version, two 2-byte varints, format, flags
        const uint32_t crc = crc32(old.data(), header_end);
        for (int i = 0; i < 4; ++i) old[header_end + size_t(i)] = uint8_t(crc >> (8 * i));
        s = parse_container(old.data(), old.size(), c);
        EXPECT_FALSE(s) << channels;
        EXPECT_NE(s.message.find("bad format byte"), std::string::npos) << s.message;
    }
    EXPECT_EQ(min_file_bytes(4096, 4), 1u);
    EXPECT_EQ(min_file_bytes(4096, 5), 2u);
    EXPECT_EQ(min_file_bytes(4096, 64), 16u);
    // 16384 x 16384 x 64 channels would be 2^34 samples: refused by its header.
    Header h;
    h.width = 16384;
    h.height = 16384;
    h.channels = 64;
    h.version = kVersion;
    std::vector<uint8_t> file;
    write_container(h, {}, {}, {1}, file);
    Container c;
    Status s = parse_container(file.data(), file.size(), c);
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("2^30 samples"), std::string::npos) << s.message;
}

TEST(Container, VersionElevenFilesDecodeAsRecorded) {
    // Written by the first version 11 encoder through oiiotool (a 32 x 24
    // crop of pic5 as six channels R, G, B, A, Z, id, 80 vertices, the
    // adaptive mesh); the recorded pixels are its six planes, 8-bit, one
    // under the other: guards the channel count's high bits and a payload
    // of more than four channels.
    const std::vector<uint8_t> file = gtri_test::read_testimage("v11_passes32.gtri");
    const std::vector<uint8_t> pgm = gtri_test::read_testimage("v11_passes32_decoded.pgm");
    const std::string header = "P5\n32 144\n255\n";
    ASSERT_EQ(pgm.size(), header.size() + 32 * 144);
    ASSERT_EQ(std::string(pgm.begin(), pgm.begin() + long(header.size())), header);
    Image out;
    FileInfo info;
    Status s = decode(file.data(), file.size(), out, info);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(info.version, 11);
    ASSERT_EQ(out.channels, 6);
    EXPECT_EQ(info.channel_names, (std::vector<std::string>{"R", "G", "B", "A", "Z", "id"}));
    int differ = 0;
    for (int c = 0; c < 6; ++c)
        for (size_t i = 0; i < size_t(32 * 24); ++i) {
            const double v = std::clamp(double(out.plane(c)[i]), 0.0, 1.0) * 255.0;
            const double d = std::fabs(v - double(pgm[header.size() + size_t(c) * 32 * 24 + i]));
            EXPECT_LT(d, 0.75) << "channel " << c << " pixel " << i;
            differ += d > 0.5;
        }
    EXPECT_LE(differ, 4) << "the recorded decoder's pixels";
}

// A 32 x 24 RGB golden file decodes to the float planes recorded in
// `recorded` (little-endian, one after the other), recorded through the
// plugin as half: the same values to within half's rounding.
static void expect_decodes_to_recorded_floats(const std::vector<uint8_t>& file, const char* recorded) {
    const std::vector<uint8_t> raw = gtri_test::read_testimage(recorded);
    ASSERT_EQ(raw.size(), size_t(32 * 24 * 3 * 4));
    Image out;
    FileInfo info;
    Status s = decode(file.data(), file.size(), out, info);
    ASSERT_TRUE(s) << s.message;
    ASSERT_EQ(out.channels, 3);
    for (size_t i = 0; i < out.data.size(); ++i) {
        float want;
        std::memcpy(&want, raw.data() + 4 * i, 4);  // (little-endian hosts)
        EXPECT_NEAR(out.data[i], want, 1e-3f * std::fabs(want) + 1e-7f) << "sample " << i;
    }
}

TEST(Container, VersionElevenLogTransferFilesDecodeAsRecorded) {
    // Written by the first version 11 encoder through oiiotool (a 32 x 24
    // half RGB image from 0.002 to 40, 60 vertices, the adaptive mesh): R, G
    // and B through the log transfer (flag bit 3, 'T' chunk 7); the recorded
    // values are its three float planes, little-endian, one after the other.
    const std::vector<uint8_t> file = gtri_test::read_testimage("v11_hdr32.gtri");
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    EXPECT_EQ(c.header.log_channels, 7u);
    EXPECT_TRUE(c.header.flags & kFlagLogTransfer);
    expect_decodes_to_recorded_floats(file, "v11_hdr32_decoded.f32");
}

TEST(Container, VersionSeventeenPqTransferFilesDecodeAsRecorded) {
    // Written by the first version 17 encoder through oiiotool (a 32 x 24
    // half RGB image from 0.002 to 40, compression gtri:70): R, G and B
    // through the PQ transfer ('T' chunk: log mask 0, PQ mask 7); the
    // recorded values are its three float planes, little-endian, one after
    // the other.
    const std::vector<uint8_t> file = gtri_test::read_testimage("v17_hdr32.gtri");
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    EXPECT_EQ(c.header.version, 17);
    EXPECT_EQ(c.header.log_channels, 0u);
    EXPECT_EQ(c.header.pq_channels, 7u);
    expect_decodes_to_recorded_floats(file, "v17_hdr32_decoded.f32");
}

// The 'T' chunk: a non-empty mask of existing channels, present exactly
// with flag bit 3, and only from version 11.
TEST(Container, HostileTransferChunksAreErrors) {
    auto file_with = [](uint8_t version, uint8_t flags, bool chunk, uint64_t mask) {
        Header h;
        h.width = 40;
        h.height = 30;
        h.channels = 3;
        h.version = kVersion;
        h.log_channels = chunk ? mask : 0;
        std::vector<uint8_t> file;
        write_container(h, {}, {}, {1, 2, 3}, file);
        // Rewrite the version and flags, then the header CRC.
        file[4] = version;
        file[8] = flags;
        const uint32_t crc = crc32(file.data(), 9);
        for (int i = 0; i < 4; ++i) file[9 + size_t(i)] = uint8_t(crc >> (8 * i));
        return file;
    };
    Container c;
    std::vector<uint8_t> good = file_with(11, kFlagLogTransfer, true, 5);
    ASSERT_TRUE(parse_container(good.data(), good.size(), c));
    EXPECT_EQ(c.header.log_channels, 5u);
    for (const auto& [file, says] : std::vector<std::pair<std::vector<uint8_t>, const char*>>{
             {file_with(11, kFlagLogTransfer, true, 8), "bad transfer chunk"},  // no channel 3
             {file_with(11, 0, true, 5), "bad transfer chunk"},                 // a chunk without the flag
             {file_with(11, kFlagLogTransfer, false, 0), "transfer chunk missing"},
             {file_with(10, kFlagLogTransfer, true, 5), "unknown header flags"}}) {
        Status s = parse_container(file.data(), file.size(), c);
        EXPECT_FALSE(s) << says;
        EXPECT_NE(s.message.find(says), std::string::npos) << s.message;
    }
}

// Version 17's 'T' chunk: the log mask, then the PQ mask when the chunk
// goes on; disjoint, within the channels, the PQ mask not written as 0,
// and no second mask before version 17.
TEST(Container, PqTransferChunksRoundTripAndHostileOnesAreErrors) {
    auto file_with = [](uint8_t version, std::vector<uint64_t> masks) {
        Header h;
        h.width = 40;
        h.height = 30;
        h.channels = 3;
        h.version = version;
        h.log_channels = 1;  // (a chunk and its flag written; its body replaced below)
        std::vector<uint8_t> file;
        write_container(h, {}, {}, {1, 2, 3}, file);
        std::vector<uint8_t> body;
        for (uint64_t m : masks) ByteWriter(body).varint(m);
        // The 'T' chunk follows the header and its CRC: tag, length, body, CRC.
        const size_t at = 4 + 1 + 1 + 1 + 1 + 1 + 4;  // (40 and 30 take one byte each)
        EXPECT_EQ(file[at], 'T');
        const size_t old_len = file[at + 1];
        std::vector<uint8_t> chunk = {uint8_t('T'), uint8_t(body.size())};
        chunk.insert(chunk.end(), body.begin(), body.end());
        const uint32_t crc = crc32(chunk.data() + 2, body.size(), crc32(chunk.data(), 1));
        for (int i = 0; i < 4; ++i) chunk.push_back(uint8_t(crc >> (8 * i)));
        file.erase(file.begin() + long(at), file.begin() + long(at + 2 + old_len + 4));
        file.insert(file.begin() + long(at), chunk.begin(), chunk.end());
        return file;
    };
    Container c;
    std::vector<uint8_t> good = file_with(17, {1, 6});
    ASSERT_TRUE(parse_container(good.data(), good.size(), c));
    EXPECT_EQ(c.header.log_channels, 1u);
    EXPECT_EQ(c.header.pq_channels, 6u);
    good = file_with(17, {0, 7});
    ASSERT_TRUE(parse_container(good.data(), good.size(), c));
    EXPECT_EQ(c.header.pq_channels, 7u);
    good = file_with(17, {5});  // a version 17 file without PQ channels
    ASSERT_TRUE(parse_container(good.data(), good.size(), c));
    EXPECT_EQ(c.header.pq_channels, 0u);
    for (const auto& [file, why] : std::vector<std::pair<std::vector<uint8_t>, const char*>>{
             {file_with(17, {3, 6}), "overlapping masks"},
             {file_with(17, {1, 8}), "no channel 3"},
             {file_with(17, {1, 0}), "a PQ mask of 0"},
             {file_with(17, {0}), "no channel at all"},
             {file_with(17, {1, 2, 4}), "a third mask"},
             {file_with(16, {1, 6}), "a PQ mask before version 17"}}) {
        Status s = parse_container(file.data(), file.size(), c);
        EXPECT_FALSE(s) << why;
        EXPECT_NE(s.message.find("bad transfer chunk"), std::string::npos) << why << ": " << s.message;
    }
    // The writer raises a file naming PQ channels to version 17.
    Header h;
    h.width = 40;
    h.height = 30;
    h.channels = 3;
    h.version = 13;
    h.pq_channels = 7;
    std::vector<uint8_t> file;
    write_container(h, {}, {}, {1, 2, 3}, file);
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    EXPECT_EQ(c.header.version, kPqTransferVersion);
    EXPECT_EQ(c.header.pq_channels, 7u);
}

// The 'C' chunk: one type per channel, mixed, the header's type the widest;
// present exactly with flag bit 4, and only from version 13.
TEST(Container, ChannelTypesRoundTripAndHostileChunksAreErrors) {
    auto file_with = [](uint8_t version, PixelType header_type, std::vector<PixelType> types, int flag) {
        Header h;
        h.width = 40;
        h.height = 30;
        h.channels = 4;
        h.version = version;
        h.pixel_type = header_type;
        h.channel_types = std::move(types);  // (written as given, checked or not)
        std::vector<uint8_t> file;
        write_container(h, {}, {}, {1, 2, 3}, file);
        if (flag >= 0) {  // the flag byte rewritten, then the header CRC
            file[8] = uint8_t(flag);
            const uint32_t crc = crc32(file.data(), 9);
            for (int i = 0; i < 4; ++i) file[9 + size_t(i)] = uint8_t(crc >> (8 * i));
        }
        return file;
    };
    const PixelType H = PixelType::Half, F = PixelType::Float, U8 = PixelType::UInt8, U16 = PixelType::UInt16;
    Container c;
    std::vector<uint8_t> good = file_with(13, F, {H, H, H, F}, -1);
    Status s = parse_container(good.data(), good.size(), c);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(c.header.channel_types, (std::vector<PixelType>{H, H, H, F}));
    EXPECT_EQ(channel_type(c.header, 0), H);
    EXPECT_EQ(channel_type(c.header, 3), F);
    // set_channel_types: one type goes to the header alone, mixed ones are kept with the widest.
    Header h;
    set_channel_types(h, {U16, U16, U16, U16});
    EXPECT_TRUE(h.channel_types.empty());
    EXPECT_EQ(h.pixel_type, U16);
    set_channel_types(h, {U8, U16, H, U8});
    EXPECT_EQ(h.pixel_type, H);
    EXPECT_EQ(h.channel_types.size(), 4u);
    for (const auto& [file, says] : std::vector<std::pair<std::vector<uint8_t>, const char*>>{
             {file_with(13, F, {H, H, F}, -1), "bad channel types chunk"},             // a channel short
             {file_with(13, H, {H, H, H, H}, -1), "bad channel types chunk"},          // not mixed
             {file_with(13, F, {H, U8, H, H}, -1), "bad channel types chunk"},         // the header's not the widest
             {file_with(13, PixelType(5), {H, PixelType(5), H, H}, -1), "bad"},        // no such type
             {file_with(13, F, {H, H, H, F}, 0), "bad channel types chunk"},           // a chunk without the flag
             {file_with(13, F, {}, kFlagChannelTypes), "channel types chunk missing"},
             {file_with(12, F, {H, H, H, F}, -1), "unknown header flags"}}) {
        s = parse_container(file.data(), file.size(), c);
        EXPECT_FALSE(s) << says;
        EXPECT_NE(s.message.find(says), std::string::npos) << s.message;
    }
}

TEST(Container, VersionThirteenChannelTypeFilesDecodeAsRecorded) {
    // Written by the first version 13 encoder through the plugin (a 32 x 24
    // image R, G, B half, Z float, matte 8-bit, 60 vertices); the recorded
    // values are its five planes as the plugin returned them (each channel
    // rounded to its type), as floats, little-endian, one after the other.
    const std::vector<uint8_t> file = gtri_test::read_testimage("v13_types32.gtri");
    const std::vector<uint8_t> raw = gtri_test::read_testimage("v13_types32_decoded.f32");
    ASSERT_EQ(raw.size(), size_t(32 * 24 * 5 * 4));
    Image out;
    FileInfo info;
    Status s = decode(file.data(), file.size(), out, info);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(info.version, 13);
    EXPECT_EQ(info.pixel_type, PixelType::Float);
    EXPECT_EQ(info.channel_types, (std::vector<PixelType>{PixelType::Half, PixelType::Half, PixelType::Half,
                                                          PixelType::Float, PixelType::UInt8}));
    EXPECT_EQ(info.channel_names, (std::vector<std::string>{"R", "G", "B", "Z", "matte"}));
    ASSERT_EQ(out.channels, 5);
    for (size_t i = 0; i < out.data.size(); ++i) {
        float want;
        std::memcpy(&want, raw.data() + 4 * i, 4);  // (little-endian hosts)
        const int c = int(i / (32 * 24));
        const float tolerance = c < 3 ? 1e-3f * std::fabs(want) + 1e-7f : c == 3 ? 1e-6f * std::fabs(want) : 0.5f / 255.0f + 1e-6f;
        EXPECT_NEAR(c == 4 ? std::clamp(out.data[i], 0.0f, 1.0f) : out.data[i], want, tolerance) << "sample " << i;
    }
}
