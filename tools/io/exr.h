// Multi-channel float32 OpenEXR through OpenImageIO, written atomically.
#pragma once

#include <string>
#include <vector>

namespace tof::io {

// Writes a (C,H,W) planar float array as one EXR with C named channels (row 0 = top).
// Throws std::runtime_error naming the file on failure; nothing is left under `path` then.
void write_exr(const std::string& path, int width, int height, const std::vector<std::string>& channel_names,
               const std::vector<float>& planar);

// Reads an EXR back as (C,H,W) planar floats with its channel names (used by tests and tools).
std::vector<float> read_exr(const std::string& path, int& width, int& height, std::vector<std::string>& channel_names);

}  // namespace tof::io
