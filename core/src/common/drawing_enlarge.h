// A drawing (a palette file's exact image) enlarged with its anti-aliased
// edges kept sharp. Bilinear interpolation alone stretches the one-pixel
// ramp of an anti-aliased edge over as many output pixels as the scale; a
// drawing's edge is a step between two colours, so where a source pixel's
// 3 x 3 neighbourhood is such a step — its darkest and brightest colours A
// and B far apart, a neighbour near A and the opposite one near B, and a
// pixel between them partly covered — each output pixel's position t from A
// to B along B - A is steepened about ½ by the scale (at most 2: the true
// edge's place is known only to a fraction of a source pixel), its part
// across B - A kept. Elsewhere, and on thin lines (whose two sides are both
// one colour), the pixels stay bilinear. No output value leaves the range of
// its source pixel's neighbourhood, so the enlargement adds no ringing.
// The rule is this decoder's, not the format's (docs/FORMAT.md, "Reading at
// other sizes").
#pragma once

namespace gtri {

// src: channels planes of src_w x src_h; dst: channels planes of
// out_w x out_h, written. For reads larger than the image in either
// direction (out_w > src_w or out_h > src_h).
void enlarge_drawing(const float* src, int src_w, int src_h, int channels, int out_w, int out_h, float* dst);

}  // namespace gtri
