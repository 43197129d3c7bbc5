// Draws the coded triangulation over a decoded image, so `iv` and other
// viewers can show the mesh (reader hint gtri:wireframe, or GTRI_WIREFRAME=1
// in the environment for tools that cannot pass hints).
#pragma once
#include "gtri/codec.h"

namespace gtri_plugin {

// Every triangle edge as a one-pixel line: red (sharp edges yellow; alpha 1)
// in colour images, in
// 1- and 2-channel images the value that contrasts with the pixel underneath.
// `mesh` is in a src_w x src_h image's pixels; `img` may be of another size
// (a scaled read, a MIP level), the mesh scaled to it.
void draw_wireframe(const gtri::Mesh& mesh, gtri::Image& img, int src_w, int src_h);

// True when the reader should draw the wireframe: the hint, else the environment.
bool wireframe_requested(int hint);

}  // namespace gtri_plugin
