// Exact integer predicates on pixel-grid points. Coordinates are below 2^17,
// so orient fits in int64 and the in-circle determinant in __int128.
#pragma once
#include <array>
#include <cstdint>

namespace gtri {

using Point = std::array<int32_t, 2>;

inline int64_t orient(const Point& a, const Point& b, const Point& c) {
    return int64_t(b[0] - a[0]) * (c[1] - a[1]) - int64_t(b[1] - a[1]) * (c[0] - a[0]);
}

// > 0 when d is inside the circle through a, b, c (orient(a,b,c) > 0).
inline __int128 incircle_exact(const Point& a, const Point& b, const Point& c, const Point& d) {
    int64_t adx = a[0] - d[0], ady = a[1] - d[1];
    int64_t bdx = b[0] - d[0], bdy = b[1] - d[1];
    int64_t cdx = c[0] - d[0], cdy = c[1] - d[1];
    __int128 alift = __int128(adx) * adx + __int128(ady) * ady;
    __int128 blift = __int128(bdx) * bdx + __int128(bdy) * bdy;
    __int128 clift = __int128(cdx) * cdx + __int128(cdy) * cdy;
    __int128 bc = __int128(bdx) * cdy - __int128(bdy) * cdx;
    __int128 ca = __int128(cdx) * ady - __int128(cdy) * adx;
    __int128 ab = __int128(adx) * bdy - __int128(ady) * bdx;
    return alift * bc + blift * ca + clift * ab;
}

// In-circle with a symbolic perturbation of the lifting (z = x^2 + y^2 + delta),
// delta decreasing steeply with the vertex index: cocircular ties are broken
// the same way whatever the insertion order, so the Delaunay triangulation of
// a point set is unique. Returns true when d is strictly inside.
// Derivation: I = I0 + da*orient(d,b,c) + db*orient(d,c,a) + dc*orient(d,a,b)
//                 - dd*orient(a,b,c); the largest delta with a nonzero factor decides.
inline bool incircle_perturbed(const Point& a, int ia, const Point& b, int ib,
                               const Point& c, int ic, const Point& d, int id) {
    __int128 det = incircle_exact(a, b, c, d);
    if (det != 0) return det > 0;
    struct Term { int index; int64_t factor; };
    Term terms[4] = {{ia, orient(d, b, c)}, {ib, orient(d, c, a)},
                     {ic, orient(d, a, b)}, {id, -orient(a, b, c)}};
    // Smallest index = largest perturbation.
    for (int k = 0; k < 4; ++k)
        for (int j = k + 1; j < 4; ++j)
            if (terms[j].index < terms[k].index) std::swap(terms[j], terms[k]);
    for (const Term& t : terms)
        if (t.factor != 0) return t.factor > 0;
    return false;
}

}  // namespace gtri
