// Test seam of the encoder (not part of the API).
#pragma once
#include <atomic>
#include <cstddef>

namespace gtri {

// > 0: the encoder keeps at most this many fits of the samples' meshes at
// any size (on its own it caps them at 4 above 2^22 pixels only). Fits let
// go are rebuilt the same when asked for again, so the files never depend
// on it; a test checks that.
extern std::atomic<size_t> fit_cache_limit_for_tests;

}  // namespace gtri
