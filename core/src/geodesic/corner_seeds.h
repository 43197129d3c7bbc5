// Corner points (Shi-Tomasi: the smaller eigenvalue of a lightly smoothed
// structure tensor, at its local maxima) as seeds for a geodesic candidate
// of `auto`. On geometric images the farthest points of the metric lie along
// edges wherever the metric is large; polygon corners and the tight bends of
// curves are where a mesh that follows the edges needs a vertex most, and
// farthest points rarely land exactly there.
#pragma once
#include <cstdint>
#include <vector>

namespace gtri {

// Up to `max_count` pixel indices, strongest first (ties by index): the
// pixels off the image border whose smaller eigenvalue is the largest in
// their 7 x 7 window and at least 0.05 of the image's largest. Empty for
// flat images and images under 8 x 8.
std::vector<int32_t> corner_points(const std::vector<const float*>& planes, int w, int h, int max_count);

}  // namespace gtri
