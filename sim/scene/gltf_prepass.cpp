#include "sim/scene/gltf_prepass.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include "tof/regular_file.h"

namespace tof::scene::detail {

namespace {

using json = nlohmann::json;

constexpr std::uint32_t kGlbMagic = 0x46546C67;   // "glTF" little endian
constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"

std::uint32_t le32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

[[noreturn]] void fail(const std::string& path, const std::string& pointer, const std::string& msg) {
  throw SceneError({path, pointer}, msg);
}

// A non-negative integer member, or `def` when absent. Anything else is an error at ptr/key.
std::uint64_t get_uint(const std::string& path, const json& obj, const std::string& ptr, const char* key, bool required,
                       std::uint64_t def) {
  auto it = obj.find(key);
  if (it == obj.end()) {
    if (required) fail(path, ptr, std::string("missing required property '") + key + "'");
    return def;
  }
  if (it->is_number_unsigned()) return it->get<std::uint64_t>();
  if (it->is_number_integer() && it->get<std::int64_t>() >= 0)
    return static_cast<std::uint64_t>(it->get<std::int64_t>());
  if (it->is_number_float()) {
    const double d = it->get<double>();
    if (d >= 0 && d < 9.0e15 && d == static_cast<double>(static_cast<std::uint64_t>(d)))
      return static_cast<std::uint64_t>(d);
  }
  fail(path, ptr + "/" + key, "expected a non-negative integer, got " + it->dump());
}

const json* get_array(const std::string& path, const json& doc, const char* key) {
  auto it = doc.find(key);
  if (it == doc.end()) return nullptr;
  if (!it->is_array()) fail(path, std::string("/") + key, "expected an array");
  return &*it;
}

// Byte size of one accessor component, 0 for an invalid componentType.
std::uint64_t component_bytes(std::uint64_t ct) {
  switch (ct) {
    case 5120:
    case 5121: return 1;  // BYTE, UNSIGNED_BYTE
    case 5122:
    case 5123: return 2;  // SHORT, UNSIGNED_SHORT
    case 5125:
    case 5126: return 4;  // UNSIGNED_INT, FLOAT
    default: return 0;
  }
}

std::uint64_t type_components(const std::string& t) {
  if (t == "SCALAR") return 1;
  if (t == "VEC2") return 2;
  if (t == "VEC3") return 3;
  if (t == "VEC4" || t == "MAT2") return 4;
  if (t == "MAT3") return 9;
  if (t == "MAT4") return 16;
  return 0;
}

// The JSON type a property must have. tinygltf silently ignores a property of the wrong type
// (a node's "translation": ["a", 0, 0] left the node at the origin, "children": "x" dropped
// its children), so the properties the loader reads are checked here, with their pointer.
enum class Kind { UInt, Number, Bool, String, Object, UIntArray, Numbers };
struct Prop {
  const char* key;
  Kind kind;
  int size = 0;  // Numbers: the exact count (0 = any)
  bool required = false;
};

void check_props(const std::string& path, const json& obj, const std::string& ptr, std::initializer_list<Prop> props) {
  for (const Prop& p : props) {
    auto it = obj.find(p.key);
    const std::string at = ptr + "/" + p.key;
    if (it == obj.end()) {
      if (p.required) fail(path, ptr, std::string("missing required property '") + p.key + "'");
      continue;
    }
    const json& v = *it;
    auto is_uint = [](const json& x) {
      if (x.is_number_unsigned()) return true;
      if (x.is_number_integer()) return x.get<std::int64_t>() >= 0;
      return x.is_number_float() && x.get<double>() >= 0 && x.get<double>() < 2147483648.0 &&
             x.get<double>() == static_cast<double>(static_cast<std::int64_t>(x.get<double>()));
    };
    switch (p.kind) {
      case Kind::UInt:
        if (!is_uint(v)) fail(path, at, "expected a non-negative integer, got " + v.dump());
        break;
      case Kind::Number:
        if (!v.is_number()) fail(path, at, "expected a number, got " + v.dump());
        break;
      case Kind::Bool:
        if (!v.is_boolean()) fail(path, at, "expected true or false, got " + v.dump());
        break;
      case Kind::String:
        if (!v.is_string()) fail(path, at, "expected a string, got " + v.dump());
        break;
      case Kind::Object:
        if (!v.is_object()) fail(path, at, "expected an object");
        break;
      case Kind::UIntArray:
        if (!v.is_array()) fail(path, at, "expected an array of non-negative integers");
        for (size_t i = 0; i < v.size(); ++i)
          if (!is_uint(v[i]))
            fail(path, at + "/" + std::to_string(i), "expected a non-negative integer, got " + v[i].dump());
        break;
      case Kind::Numbers:
        if (!v.is_array() || (p.size > 0 && v.size() != static_cast<size_t>(p.size)))
          fail(path, at,
               "expected an array of " + (p.size > 0 ? std::to_string(p.size) + " " : std::string()) + "numbers");
        for (size_t i = 0; i < v.size(); ++i)
          if (!v[i].is_number()) fail(path, at + "/" + std::to_string(i), "expected a number, got " + v[i].dump());
        break;
    }
  }
}

// Each element of the top-level array `key` must be an object; `each` checks it.
// `prefix` is the pointer of `doc` ("" at the top level).
template <class F>
void for_each_object(const std::string& path, const json& doc, const char* key, F each,
                     const std::string& prefix = "") {
  auto it = doc.find(key);
  if (it == doc.end()) return;
  if (!it->is_array()) fail(path, prefix + "/" + key, "expected an array");
  for (size_t i = 0; i < it->size(); ++i) {
    const std::string ptr = prefix + "/" + key + "/" + std::to_string(i);
    if (!(*it)[i].is_object()) fail(path, ptr, "expected an object");
    each((*it)[i], ptr);
  }
}

void check_types(const std::string& path, const json& doc) {
  check_props(path, doc, "", {{"scene", Kind::UInt}});
  for_each_object(path, doc, "scenes", [&](const json& o, const std::string& p) {
    check_props(path, o, p, {{"nodes", Kind::UIntArray}});
  });
  for_each_object(path, doc, "nodes", [&](const json& o, const std::string& p) {
    check_props(path, o, p,
                {{"children", Kind::UIntArray},
                 {"mesh", Kind::UInt},
                 {"camera", Kind::UInt},
                 {"skin", Kind::UInt},
                 {"matrix", Kind::Numbers, 16},
                 {"translation", Kind::Numbers, 3},
                 {"rotation", Kind::Numbers, 4},
                 {"scale", Kind::Numbers, 3},
                 {"extensions", Kind::Object}});
  });
  for_each_object(path, doc, "meshes", [&](const json& o, const std::string& p) {
    auto prims = o.find("primitives");
    if (prims == o.end() || !prims->is_array()) return;  // reported with the accessor checks
    for (size_t j = 0; j < prims->size(); ++j)
      if ((*prims)[j].is_object())
        check_props(path, (*prims)[j], p + "/primitives/" + std::to_string(j),
                    {{"material", Kind::UInt}, {"mode", Kind::UInt}});
  });
  auto texture_info = [&](const json& o, const std::string& p, const char* key) {
    auto it = o.find(key);
    if (it == o.end()) return;
    if (!it->is_object()) fail(path, p + "/" + key, "expected an object");
    check_props(path, *it, p + "/" + key, {{"index", Kind::UInt, 0, true}, {"texCoord", Kind::UInt}});
  };
  for_each_object(path, doc, "materials", [&](const json& o, const std::string& p) {
    check_props(path, o, p,
                {{"pbrMetallicRoughness", Kind::Object},
                 {"doubleSided", Kind::Bool},
                 {"alphaMode", Kind::String},
                 {"extensions", Kind::Object}});
    auto pbr = o.find("pbrMetallicRoughness");
    if (pbr == o.end()) return;
    const std::string q = p + "/pbrMetallicRoughness";
    check_props(
        path, *pbr, q,
        {{"baseColorFactor", Kind::Numbers, 4}, {"metallicFactor", Kind::Number}, {"roughnessFactor", Kind::Number}});
    texture_info(*pbr, q, "baseColorTexture");
    texture_info(*pbr, q, "metallicRoughnessTexture");
  });
  for_each_object(path, doc, "textures", [&](const json& o, const std::string& p) {
    check_props(path, o, p, {{"source", Kind::UInt}, {"sampler", Kind::UInt}});
  });
  for_each_object(path, doc, "images", [&](const json& o, const std::string& p) {
    check_props(path, o, p, {{"uri", Kind::String}, {"bufferView", Kind::UInt}, {"mimeType", Kind::String}});
    if (!o.contains("uri") && !o.contains("bufferView"))
      fail(path, p, "needs a 'uri' or a 'bufferView' (with 'mimeType')");
    if (o.contains("bufferView") && !o.contains("mimeType"))
      fail(path, p, "an image in a bufferView needs 'mimeType' (image/png or image/jpeg)");
  });
  for_each_object(path, doc, "skins", [&](const json& o, const std::string& p) {
    check_props(path, o, p, {{"joints", Kind::UIntArray, 0, true}});
  });
  auto ext = doc.find("extensions");
  if (ext != doc.end() && ext->is_object()) {
    auto lp = ext->find("KHR_lights_punctual");
    if (lp != ext->end() && lp->is_object())
      for_each_object(
          path, *lp, "lights",
          [&](const json& o, const std::string& q) {
            check_props(path, o, q,
                        {{"type", Kind::String, 0, true},
                         {"intensity", Kind::Number},
                         {"color", Kind::Numbers, 3},
                         {"range", Kind::Number},
                         {"spot", Kind::Object}});
            if (o.contains("spot"))
              check_props(path, o["spot"], q + "/spot",
                          {{"innerConeAngle", Kind::Number}, {"outerConeAngle", Kind::Number}});
          },
          "/extensions/KHR_lights_punctual");
  }
}

}  // namespace

bool check_regular_file(const std::string& file, bool* exists, std::uint64_t* size, std::string* why) {
  struct stat st {};
  *exists = ::stat(file.c_str(), &st) == 0;
  if (!*exists) return true;
  *why = files::refusal(file, st, kMaxFileBytes);
  *size = static_cast<std::uint64_t>(st.st_size);
  return why->empty();
}

bool read_regular_file(const std::string& file, std::vector<unsigned char>* out, std::string* why) {
  return files::read_regular(file, out, why, kMaxFileBytes);
}

const std::vector<std::string>& supported_required_extensions() {
  // KHR_lights_punctual is implemented (ToF emitter). KHR_materials_transmission / _ior /
  // _volume / _diffuse_transmission and the project's TOF_materials_fluorescence /
  // TOF_materials_subsurface are parsed into Material (docs/materials.md); the others
  // are recorded in Material::extensions only.
  static const std::vector<std::string> kSupported = {
      "KHR_lights_punctual",
      "KHR_materials_emissive_strength",
      "KHR_materials_ior",
      "KHR_materials_specular",
      "KHR_materials_transmission",
      "KHR_materials_volume",
      "KHR_materials_diffuse_transmission",
      "TOF_materials_fluorescence",
      "TOF_materials_subsurface",
  };
  return kSupported;
}

std::string uri_decode(const std::string& uri) {
  std::string out;
  out.reserve(uri.size());
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && hex(uri[i + 1]) >= 0 && hex(uri[i + 2]) >= 0) {
      out.push_back(static_cast<char>(hex(uri[i + 1]) * 16 + hex(uri[i + 2])));
      i += 2;
    } else {
      out.push_back(uri[i]);
    }
  }
  return out;
}

RawGltf read_container(const std::string& path) {
  RawGltf raw;
  std::string why;
  if (!read_regular_file(path, &raw.bytes, &why)) fail(path, "", why.substr(path.size() + 2));  // "path: reason"
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  raw.base_dir = parent.empty() ? std::string() : parent.string() + "/";

  const auto& b = raw.bytes;
  const std::uint64_t size = b.size();
  raw.is_glb = size >= 4 && le32(b.data()) == kGlbMagic;
  if (!raw.is_glb) {
    raw.json_text.assign(b.begin(), b.end());
    return raw;
  }
  // GLB container, glTF 2.0 spec section 4.4.
  if (size < 20) fail(path, "", "truncated GLB: " + std::to_string(size) + " bytes, header needs 20");
  if (size > std::numeric_limits<std::uint32_t>::max()) fail(path, "", "GLB larger than 4 GiB");
  const std::uint32_t version = le32(&b[4]);
  const std::uint64_t length = le32(&b[8]);
  if (version != 2) fail(path, "", "unsupported GLB version " + std::to_string(version));
  if (length > size)
    fail(path, "", "truncated GLB: header length " + std::to_string(length) + " > file size " + std::to_string(size));
  if (length < 20) fail(path, "", "GLB header length " + std::to_string(length) + " < 20");
  const std::uint64_t json_len = le32(&b[12]);
  if (le32(&b[16]) != kChunkJson) fail(path, "", "GLB chunk 0 is not of type JSON");
  if (json_len == 0 || 20 + json_len > length)
    fail(path, "", "GLB JSON chunk length " + std::to_string(json_len) + " exceeds the file");
  raw.json_text.assign(reinterpret_cast<const char*>(&b[20]), json_len);
  std::uint64_t pos = 20 + json_len;
  if (pos < length) {
    if (pos + 8 > length) fail(path, "", "truncated GLB chunk header at byte " + std::to_string(pos));
    const std::uint64_t chunk_len = le32(&b[pos]);
    const std::uint32_t chunk_type = le32(&b[pos + 4]);
    if (chunk_type != kChunkBin) fail(path, "", "GLB chunk 1 is not of type BIN");
    if (pos + 8 + chunk_len > length)
      fail(path, "", "truncated GLB: BIN chunk of " + std::to_string(chunk_len) + " bytes exceeds the file");
    if (chunk_len < 4 || chunk_len % 4 != 0)
      fail(path, "", "GLB BIN chunk length " + std::to_string(chunk_len) + " is not a positive multiple of 4");
    raw.has_bin = true;
    raw.bin_length = chunk_len;
  }
  return raw;
}

namespace {

// The checks of prevalidate, in document order; each fails with the pointer of the bad value.

void check_required_extensions(const std::string& path, const json& doc) {
  // extensionsRequired (glTF 2.0 section 3.12): anything not implemented must be rejected.
  if (const json* req = get_array(path, doc, "extensionsRequired")) {
    const auto& ok = supported_required_extensions();
    for (size_t n = 0; n < req->size(); ++n) {
      const std::string ptr = "/extensionsRequired/" + std::to_string(n);
      if (!(*req)[n].is_string()) fail(path, ptr, "expected a string");
      const std::string ext = (*req)[n].get<std::string>();
      if (std::find(ok.begin(), ok.end(), ext) == ok.end()) {
        std::string list;
        for (const auto& s : ok) list += (list.empty() ? "" : ", ") + s;
        fail(path, ptr, "required extension '" + ext + "' is not supported (supported: " + list + ")");
      }
    }
  }
}

// Returns each buffer's byteLength.
std::vector<std::uint64_t> check_buffers(const std::string& path, const RawGltf& raw, const json& doc) {
  // Buffers: the data must exist and its length equal byteLength.
  std::vector<std::uint64_t> buffer_len;
  if (const json* buffers = get_array(path, doc, "buffers")) {
    for (size_t i = 0; i < buffers->size(); ++i) {
      const std::string ptr = "/buffers/" + std::to_string(i);
      const json& bj = (*buffers)[i];
      if (!bj.is_object()) fail(path, ptr, "expected an object");
      const std::uint64_t byte_length = get_uint(path, bj, ptr, "byteLength", true, 0);
      if (byte_length == 0) fail(path, ptr + "/byteLength", "must be >= 1");
      auto uri_it = bj.find("uri");
      if (uri_it == bj.end()) {
        if (!(raw.is_glb && i == 0))
          fail(path, ptr, "buffer has no uri (only buffer 0 of a .glb may use the BIN chunk)");
        if (!raw.has_bin) fail(path, ptr, "buffer refers to the GLB BIN chunk, but the file has none");
        if (raw.bin_length < byte_length || raw.bin_length > byte_length + 3)
          fail(path, ptr,
               "GLB BIN chunk has " + std::to_string(raw.bin_length) + " bytes, byteLength is " +
                   std::to_string(byte_length));
      } else {
        if (!uri_it->is_string()) fail(path, ptr + "/uri", "expected a string");
        const std::string uri = uri_it->get<std::string>();
        std::uint64_t actual = 0;
        if (uri.rfind("data:", 0) == 0) {
          std::vector<unsigned char> data;
          std::string mime;
          if (!tinygltf::DecodeDataURI(&data, mime, uri, 0, false))
            fail(path, ptr,
                 "cannot decode the data URI (expected base64 application/octet-stream "
                 "or application/gltf-buffer)");
          actual = data.size();
        } else {
          const std::string file = raw.base_dir + uri_decode(uri);
          bool exists = false;
          std::string why;
          if (!check_regular_file(file, &exists, &actual, &why)) fail(path, ptr + "/uri", why);
          if (!exists) fail(path, ptr, "buffer file '" + file + "' not found");
        }
        if (actual != byte_length)
          fail(path, ptr,
               "buffer data has " + std::to_string(actual) + " bytes, byteLength is " + std::to_string(byte_length) +
                   (actual < byte_length ? " (short buffer)" : ""));
      }
      buffer_len.push_back(byte_length);
    }
  }
  return buffer_len;
}

struct View {
  std::uint64_t len, stride;
};

std::vector<View> check_buffer_views(const std::string& path, const json& doc,
                                     const std::vector<std::uint64_t>& buffer_len) {
  // Buffer views: inside their buffer (glTF 2.0 section 3.6.2).
  std::vector<View> views_info;
  if (const json* views = get_array(path, doc, "bufferViews")) {
    for (size_t i = 0; i < views->size(); ++i) {
      const std::string ptr = "/bufferViews/" + std::to_string(i);
      const json& v = (*views)[i];
      if (!v.is_object()) fail(path, ptr, "expected an object");
      const std::uint64_t buf = get_uint(path, v, ptr, "buffer", true, 0);
      if (buf >= buffer_len.size())
        fail(path, ptr + "/buffer",
             "buffer index " + std::to_string(buf) + " out of range (" + std::to_string(buffer_len.size()) +
                 " buffers)");
      const std::uint64_t off = get_uint(path, v, ptr, "byteOffset", false, 0);
      const std::uint64_t len = get_uint(path, v, ptr, "byteLength", true, 0);
      if (len == 0) fail(path, ptr + "/byteLength", "must be >= 1");
      if (off > buffer_len[buf] || len > buffer_len[buf] - off)
        fail(path, ptr,
             "byte range [" + std::to_string(off) + ", " + std::to_string(off + len) + ") exceeds buffer " +
                 std::to_string(buf) + " of " + std::to_string(buffer_len[buf]) + " bytes");
      const std::uint64_t stride = get_uint(path, v, ptr, "byteStride", false, 0);
      if (stride != 0 && (stride < 4 || stride > 252 || stride % 4 != 0))
        fail(path, ptr + "/byteStride", "must be a multiple of 4 in [4, 252], got " + std::to_string(stride));
      views_info.push_back({len, stride});
    }
  }
  return views_info;
}

// Returns, per accessor, whether it has a bufferView.
std::vector<char> check_accessors(const std::string& path, const json& doc, const std::vector<View>& views_info) {
  // Accessors (glTF 2.0 section 3.6.2; tinygltf reports some of these without a pointer).
  std::vector<char> accessor_has_view;
  if (const json* accs = get_array(path, doc, "accessors")) {
    for (size_t i = 0; i < accs->size(); ++i) {
      const std::string ptr = "/accessors/" + std::to_string(i);
      const json& a = (*accs)[i];
      if (!a.is_object()) fail(path, ptr, "expected an object");
      const std::uint64_t ct = get_uint(path, a, ptr, "componentType", true, 0);
      const std::uint64_t csize = component_bytes(ct);
      if (csize == 0)
        fail(path, ptr + "/componentType", "expected 5120, 5121, 5122, 5123, 5125 or 5126, got " + std::to_string(ct));
      auto type_it = a.find("type");
      if (type_it == a.end()) fail(path, ptr, "missing required property 'type'");
      const std::uint64_t ncomp = type_it->is_string() ? type_components(type_it->get<std::string>()) : 0;
      if (ncomp == 0)
        fail(path, ptr + "/type", "expected SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4, got " + type_it->dump());
      const std::uint64_t count = get_uint(path, a, ptr, "count", true, 0);
      if (count == 0) fail(path, ptr + "/count", "must be >= 1");
      if (a.contains("normalized") && !a["normalized"].is_boolean())
        fail(path, ptr + "/normalized", "expected true or false");
      const std::uint64_t off = get_uint(path, a, ptr, "byteOffset", false, 0);
      if (a.contains("sparse")) {  // sec. 3.6.2.3; tinygltf names no pointer for these
        const json& sp = a["sparse"];
        const std::string sptr = ptr + "/sparse";
        if (!sp.is_object()) fail(path, sptr, "expected an object");
        check_props(
            path, sp, sptr,
            {{"count", Kind::UInt, 0, true}, {"indices", Kind::Object, 0, true}, {"values", Kind::Object, 0, true}});
        check_props(
            path, sp["indices"], sptr + "/indices",
            {{"bufferView", Kind::UInt, 0, true}, {"componentType", Kind::UInt, 0, true}, {"byteOffset", Kind::UInt}});
        check_props(path, sp["values"], sptr + "/values",
                    {{"bufferView", Kind::UInt, 0, true}, {"byteOffset", Kind::UInt}});
      }
      const bool has_view = a.contains("bufferView");
      accessor_has_view.push_back(has_view);
      if (!has_view) continue;
      const std::uint64_t v = get_uint(path, a, ptr, "bufferView", true, 0);
      if (v >= views_info.size())
        fail(path, ptr + "/bufferView",
             "bufferView index " + std::to_string(v) + " out of range (" + std::to_string(views_info.size()) +
                 " bufferViews)");
      // byteOffset + stride * (count - 1) + element size <= byteLength (sec. 3.6.2.4),
      // overflow-safe.
      const std::uint64_t elem = csize * ncomp, len = views_info[v].len;
      const std::uint64_t stride = views_info[v].stride ? views_info[v].stride : elem;
      const bool ok = off <= len && elem <= len - off && (count - 1) <= (len - off - elem) / stride;
      if (!ok)
        fail(path, ptr,
             "needs byteOffset " + std::to_string(off) + " + " + std::to_string(count - 1) + " x stride " +
                 std::to_string(stride) + " + " + std::to_string(elem) + " bytes, but bufferView " + std::to_string(v) +
                 " has byteLength " + std::to_string(len));
    }
  }
  return accessor_has_view;
}

void check_mesh_primitives(const std::string& path, const json& doc, const std::vector<char>& accessor_has_view) {
  // Mesh primitives name accessors that exist (tinygltf: "primitive indices accessor out of
  // bounds", "accessor[k] invalid bufferView", without a pointer).
  for_each_object(path, doc, "meshes", [&](const json& m, const std::string& mptr) {
    auto prims = m.find("primitives");
    if (prims == m.end()) fail(path, mptr, "missing required property 'primitives'");
    if (!prims->is_array()) fail(path, mptr + "/primitives", "expected an array");
    for (size_t j = 0; j < prims->size(); ++j) {
      const std::string pptr = mptr + "/primitives/" + std::to_string(j);
      const json& p = (*prims)[j];
      if (!p.is_object()) fail(path, pptr, "expected an object");
      auto attrs = p.find("attributes");
      if (attrs == p.end()) fail(path, pptr, "missing required property 'attributes'");
      if (!attrs->is_object()) fail(path, pptr + "/attributes", "expected an object");
      for (auto it = attrs->begin(); it != attrs->end(); ++it) {
        const std::uint64_t k = get_uint(path, *attrs, pptr + "/attributes", it.key().c_str(), true, 0);
        if (k >= accessor_has_view.size())
          fail(path, pptr + "/attributes/" + it.key(),
               "accessor index " + std::to_string(k) + " out of range (" + std::to_string(accessor_has_view.size()) +
                   " accessors)");
      }
      if (p.contains("indices")) {
        const std::uint64_t k = get_uint(path, p, pptr, "indices", true, 0);
        if (k >= accessor_has_view.size())
          fail(path, pptr + "/indices",
               "accessor index " + std::to_string(k) + " out of range (" + std::to_string(accessor_has_view.size()) +
                   " accessors)");
        if (!accessor_has_view[k])
          fail(path, "/accessors/" + std::to_string(k), "index accessor (" + pptr + "/indices) has no bufferView");
      }
    }
  });
}

void check_cameras(const std::string& path, const json& doc) {
  // Cameras: the properties tinygltf requires (it names no pointer when one is missing).
  for_each_object(path, doc, "cameras", [&](const json& c, const std::string& ptr) {
    auto type = c.find("type");
    if (type == c.end() || !type->is_string())
      fail(path, ptr + "/type", "expected \"perspective\" or \"orthographic\"");
    if (type->get<std::string>() != "perspective") return;
    auto pc = c.find("perspective");
    if (pc == c.end() || !pc->is_object()) fail(path, ptr + "/perspective", "expected an object");
    for (const char* key : {"yfov", "znear"})
      if (!pc->contains(key) || !(*pc)[key].is_number()) fail(path, ptr + "/perspective/" + key, "expected a number");
  });
}

void check_images(const std::string& path, const RawGltf& raw, const json& doc, std::size_t num_views) {
  // Images stored in buffer views (tinygltf reads them without a range check).
  if (const json* images = get_array(path, doc, "images")) {
    for (size_t i = 0; i < images->size(); ++i) {
      const std::string ptr = "/images/" + std::to_string(i);
      const json& im = (*images)[i];
      if (!im.is_object()) fail(path, ptr, "expected an object");
      if (im.contains("bufferView")) {
        const std::uint64_t v = get_uint(path, im, ptr, "bufferView", true, 0);
        if (v >= num_views) fail(path, ptr + "/bufferView", "bufferView index " + std::to_string(v) + " out of range");
      }
      // An external image is read whether or not a material uses it: it must be a regular
      // file of bounded size (a FIFO would block the load). A missing file is a tinygltf
      // warning, and an error only if a material uses the image.
      auto uri = im.find("uri");
      if (uri != im.end() && uri->is_string() && uri->get<std::string>().rfind("data:", 0) != 0) {
        bool exists = false;
        std::uint64_t size = 0;
        std::string why;
        if (!check_regular_file(raw.base_dir + uri_decode(uri->get<std::string>()), &exists, &size, &why))
          fail(path, ptr + "/uri", why);
      }
    }
  }
}

}  // namespace

bool prevalidate(const std::string& path, const RawGltf& raw) {
  const json doc = json::parse(raw.json_text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded() || !doc.is_object()) return false;
  check_required_extensions(path, doc);
  const std::vector<std::uint64_t> buffer_len = check_buffers(path, raw, doc);
  const std::vector<View> views = check_buffer_views(path, doc, buffer_len);
  const std::vector<char> accessor_has_view = check_accessors(path, doc, views);
  check_mesh_primitives(path, doc, accessor_has_view);
  check_cameras(path, doc);
  check_types(path, doc);
  check_images(path, raw, doc, views.size());
  return true;
}

}  // namespace tof::scene::detail
