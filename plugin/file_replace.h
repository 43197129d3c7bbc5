// Writing a finished file without risking the one it replaces: the bytes go
// to a temporary file beside the target, are flushed to disk, and only then
// renamed over it, so a failure (a full disk, a file-size limit, a signal)
// leaves the old file as it was. A target that is not a regular file (a
// device such as /dev/full, a pipe) is written in place: it cannot be
// replaced; a symbolic link is followed, so the link stays a link.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace gtri_plugin {

// Why `path` cannot receive a file at all (a directory, a missing or
// read-only folder), or "" if it can: checked at open(), before the encode.
std::string target_problem(const std::string& path);

// Writes `size` bytes to `path` as above. False, with `error` naming the
// system's reason, on any failure; the target is then untouched (regular
// files) and no temporary file is left behind.
bool write_file_replacing(const std::string& path, const uint8_t* data, size_t size, std::string& error);

}  // namespace gtri_plugin
