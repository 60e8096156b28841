// Internal to the glTF loader: checks made on the raw file before tinygltf sees it.
// tinygltf 2.7 trusts parts of the file (e.g. an image's bufferView range) and reports buffer
// problems without a JSON pointer, so the container (GLB chunks), extensionsRequired, buffers
// and bufferViews are validated here first, each error naming its JSON pointer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/scene/scene.h"

namespace tof::scene::detail {

// Largest file (scene, buffer or image) the loader reads, bytes (docs/scenes.md): a bound on
// what a file can make it allocate.
inline constexpr std::uint64_t kMaxFileBytes = std::uint64_t(1) << 30;  // = files::kMaxFileBytes

// Reads `file` whole when it is a regular file of at most kMaxFileBytes. Returns false with
// *why set otherwise ("is a FIFO, not a regular file", "larger than ...", "cannot open ...").
// Never blocks on a FIFO or device (tof/regular_file.h).
bool read_regular_file(const std::string& file, std::vector<unsigned char>* out, std::string* why);

// The same checks without reading. Returns false with *why set when `file` exists but is not
// a regular file or is too large; true (and *exists = false) when it does not exist.
bool check_regular_file(const std::string& file, bool* exists, std::uint64_t* size, std::string* why);

// The file split into its parts. For a .gltf, json_text is the whole file and bin is empty.
struct RawGltf {
  bool is_glb = false;
  std::vector<unsigned char> bytes;  // the whole file
  std::string json_text;             // the JSON (chunk 0 for a GLB)
  bool has_bin = false;              // GLB BIN chunk present
  std::uint64_t bin_length = 0;      // its length in bytes (>= buffer 0 byteLength, padded to 4)
  std::string base_dir;              // directory external URIs are relative to ("" or "dir/")
};

// Reads `path` (read_regular_file) and splits a GLB (detected by its magic bytes "glTF", not by extension) into
// its chunks. Throws SceneError at pointer "" when the file cannot be read or the GLB
// container is inconsistent (truncated, bad chunk lengths or types).
RawGltf read_container(const std::string& path);

// Validates the parsed JSON document without tinygltf. Returns false (and checks nothing)
// when `json_text` is not a JSON object, so that tinygltf reports the syntax error itself.
// Otherwise throws SceneError on the first of:
//  - /extensionsRequired/n: an extension the loader does not implement;
//  - /buffers/i: missing or unreadable external file, undecodable data URI, data length
//    != byteLength (GLB BIN chunk: byteLength <= chunk length <= byteLength + 3);
//  - /bufferViews/i: buffer index out of range, range outside the buffer, bad byteStride;
//  - /accessors/k: componentType, type, count, bufferView index, byte range in the view;
//  - /meshes/i/primitives/j: attributes and indices naming accessors that exist (an index
//    accessor with a bufferView);
//  - /cameras/i: type, perspective yfov / znear present;
//  - /images/i/bufferView: index out of range; /images/i/uri: names an existing file that is
//    not a regular file (FIFO, device, directory) or is larger than kMaxFileBytes.
bool prevalidate(const std::string& path, const RawGltf& raw);

// The extensions a file may list in extensionsRequired.
const std::vector<std::string>& supported_required_extensions();

// Percent-decoding of a relative URI ("my%20file.bin" -> "my file.bin").
std::string uri_decode(const std::string& uri);

}  // namespace tof::scene::detail
