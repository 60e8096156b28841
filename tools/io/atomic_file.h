// Outputs are written to a temporary name beside the final one and renamed when complete,
// so a failed run never leaves a half-written file under a final name.
#pragma once

#include <string>
#include <string_view>

namespace tof::io {

// The temporary name used for `path` (same folder, so rename(2) is atomic). The extension
// is kept last so that writers that pick a format by extension (OpenImageIO) still work.
std::string temporary_name(const std::string& path);

// Writes `contents` to `path` atomically. Throws std::runtime_error naming the file.
void write_file_atomic(const std::string& path, std::string_view contents);

// Renames a finished temporary file onto its final name (throws naming both on failure).
void commit_temporary(const std::string& tmp, const std::string& path);

// Creates `dir` and its parents if missing; throws naming it when it cannot.
void ensure_directory(const std::string& dir);

}  // namespace tof::io
