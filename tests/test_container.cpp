#include <gtest/gtest.h>

#include "format/container.h"
#include "common/crc32.h"
#include "format/metadata.h"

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
    EXPECT_GE(file.size(), min_file_bytes(uint64_t(h.width) * h.height));
    EXPECT_LE(file.size(), min_file_bytes(uint64_t(h.width) * h.height) + 8);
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
    for (int version : {7, 8}) {
        std::vector<uint8_t> body = {0xFF, 0xFF, 0xFF, 0xFF, 0x0F};  // 2^32-1 items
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
