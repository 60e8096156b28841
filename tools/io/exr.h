// Multi-channel float32 OpenEXR through OpenImageIO, written atomically.
#pragma once

#include <string>
#include <variant>
#include <vector>

namespace tof::io {

// A header attribute of write_exr: a string, a double or an int (e.g. "tof:start_s").
struct ExrAttribute {
  std::string name;
  std::variant<std::string, double, int> value;
};

// Writes a (C,H,W) planar float array as one EXR with C named channels (row 0 = top) and the
// given extra header attributes. Throws std::runtime_error naming the file on failure; nothing
// is left under `path` then. The header carries no capture date: the same pixels give the same bytes.
void write_exr(const std::string& path, int width, int height, const std::vector<std::string>& channel_names,
               const std::vector<float>& planar, const std::vector<ExrAttribute>& attributes = {});

// Removes the attribute `attribute` from a single-part scanline EXR held in `file`, shifting
// the chunk offset table to match. Returns false (file unchanged) when the layout is not that.
// Used to drop OpenImageIO's wall-clock capDate so that EXRs are byte-reproducible.
bool strip_exr_attribute(std::string& file, const std::string& attribute);

// Reads an EXR back as (C,H,W) planar floats with its channel names (used by tests and tools).
std::vector<float> read_exr(const std::string& path, int& width, int& height, std::vector<std::string>& channel_names);

}  // namespace tof::io
