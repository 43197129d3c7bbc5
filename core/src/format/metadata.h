// The 'M' chunk: the image's attributes, carried untouched (docs/FORMAT.md,
// "M: metadata"). Up to version 7 every item spells out its name and the
// writer's type hint. From version 8 the compact form: a well-known name is
// an index into a fixed table, a hint that says no more than the values'
// own type and count is left out, integers are zigzag varints, and a string
// that shares its end with an earlier item's string (oiiotool's Software
// and Exif:ImageHistory end alike) is its own start and a reference to that
// end. From version 10 the same items range-coded, strings through a text
// model primed with a dictionary of typical metadata (text_coder.h), or the
// compact bytes where those are smaller. At low rates these bytes are the
// image's.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gtri/codec.h"

namespace gtri {

// The first version whose 'M' chunk is compact.
constexpr int kCompactMetadataVersion = 8;
// The first version whose 'M' chunk may be range-coded.
constexpr int kCodedMetadataVersion = 10;

void write_metadata(const std::vector<MetaItem>& items, int version, std::vector<uint8_t>& out);
// The version 10 coded layout alone (no layout byte), whatever its size:
// write_metadata's candidate, and the way tests build hostile bodies.
void write_coded_metadata(const std::vector<MetaItem>& items, std::vector<uint8_t>& out);
Status parse_metadata(const uint8_t* data, size_t size, int version, std::vector<MetaItem>& items);

}  // namespace gtri
