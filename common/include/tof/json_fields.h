// Reading a settings object from JSON with errors that say where: every failure is a
// JsonError whose what() reads "rig.json: /emitter/baseline_m: expected an array of 3
// numbers, got a string". Unknown keys are errors too (a misspelt key must not be ignored).
//
// Usage:
//   tof::json::Fields f(j, "rig.json");          // j must be an object
//   f.get("spp", settings.spp);                  // optional: leaves the default when absent
//   f.require("frequencies_hz", settings.freqs); // required
//   if (auto e = f.object("emitter")) { e->get(...); e->finish(); }
//   f.finish();                                  // throws on keys nobody read
#pragma once

#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "tof/regular_file.h"

namespace tof::json {

// Bad input, so an invalid_argument: callers that validate settings catch one type.
class JsonError : public std::invalid_argument {
 public:
  JsonError(const std::string& file, const std::string& pointer, const std::string& message)
      : std::invalid_argument(file + ": " + (pointer.empty() ? "/" : pointer) + ": " + message), pointer_(pointer) {}
  const std::string& pointer() const { return pointer_; }

 private:
  std::string pointer_;
};

// JSON Pointer escaping of one reference token (RFC 6901).
inline std::string escape_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

inline std::string type_name(const nlohmann::json& j) { return j.type_name(); }

// Converts one value, throwing JsonError at `pointer` when it has the wrong type.
template <class T>
void convert(const nlohmann::json& j, T& out, const std::string& file, const std::string& pointer) {
  if constexpr (std::is_same_v<T, nlohmann::json>) {
    out = j;
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) throw JsonError(file, pointer, "expected true or false, got " + type_name(j));
    out = j.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    if (!j.is_number_integer() && !(j.is_number_float() && std::floor(j.get<double>()) == j.get<double>()))
      throw JsonError(file, pointer, "expected an integer, got " + (j.is_number() ? j.dump() : type_name(j)));
    if constexpr (std::is_unsigned_v<T>) {
      if (j.is_number_integer() && !j.is_number_unsigned() && j.get<long long>() < 0)
        throw JsonError(file, pointer, "expected a non-negative integer, got " + j.dump());
    }
    // Out of T's range is an error, never a wrapped or undefined conversion (1e300 -> int).
    const double lo = std::is_signed_v<T> ? -std::ldexp(1.0, std::numeric_limits<T>::digits) : 0.0;
    const double hi = std::ldexp(1.0, std::numeric_limits<T>::digits);  // exclusive
    const bool in_range =
        j.is_number_float() ? j.get<double>() >= lo && j.get<double>() < hi
        : j.is_number_unsigned()
            ? j.get<unsigned long long>() <= static_cast<unsigned long long>(std::numeric_limits<T>::max())
            : j.get<long long>() >= static_cast<long long>(std::numeric_limits<T>::min()) &&
                  (j.get<long long>() < 0 || static_cast<unsigned long long>(j.get<long long>()) <=
                                                 static_cast<unsigned long long>(std::numeric_limits<T>::max()));
    if (!in_range)
      throw JsonError(file, pointer,
                      "expected an integer in " + std::to_string(std::numeric_limits<T>::min()) + ".." +
                          std::to_string(std::numeric_limits<T>::max()) + ", got " + j.dump());
    out = j.is_number_float() ? static_cast<T>(j.get<double>()) : j.get<T>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!j.is_number()) throw JsonError(file, pointer, "expected a number, got " + type_name(j));
    out = j.get<T>();
    if (!std::isfinite(out)) throw JsonError(file, pointer, "expected a finite number, got " + j.dump());
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!j.is_string()) throw JsonError(file, pointer, "expected a string, got " + type_name(j));
    out = j.get<std::string>();
  } else {
    // std::vector<U>
    if (!j.is_array()) throw JsonError(file, pointer, "expected an array, got " + type_name(j));
    out.clear();
    out.resize(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) convert(j[i], out[i], file, pointer + "/" + std::to_string(i));
  }
}

class Fields {
 public:
  Fields(const nlohmann::json& j, std::string file, std::string pointer = "")
      : j_(j), file_(std::move(file)), pointer_(std::move(pointer)) {
    if (!j_.is_object()) throw JsonError(file_, pointer_, "expected an object, got " + type_name(j_));
  }

  bool has(const std::string& key) const { return j_.contains(key); }
  std::string pointer(const std::string& key) const { return pointer_ + "/" + escape_token(key); }
  const std::string& file() const { return file_; }
  const std::string& pointer() const { return pointer_; }

  // Optional field: `out` keeps its value when the key is absent (or null).
  template <class T>
  bool get(const std::string& key, T& out) {
    seen_.insert(key);
    auto it = j_.find(key);
    if (it == j_.end() || it->is_null()) return false;
    convert(*it, out, file_, pointer(key));
    return true;
  }

  // Integer field with a lower bound (and int's upper bound).
  bool get_int(const std::string& key, int& out, long long lo) {
    long long v = out;
    if (!get(key, v)) return false;
    if (v < lo || v > 2147483647LL)
      fail(key, "expected an integer >= " + std::to_string(lo) + ", got " + std::to_string(v));
    out = static_cast<int>(v);
    return true;
  }

  // Number field that must satisfy ok(v); `expected` says what was expected.
  template <class Pred>
  bool get_checked(const std::string& key, double& out, Pred ok, const std::string& expected) {
    double v = out;
    if (!get(key, v)) return false;
    if (!ok(v)) fail(key, "expected " + expected + ", got " + nlohmann::json(v).dump());
    out = v;
    return true;
  }

  // String field naming one of `names`; the error lists the valid names.
  template <class E>
  bool get_enum(const std::string& key, E& out, const std::vector<std::pair<const char*, E>>& names) {
    std::string v;
    if (!get(key, v)) return false;
    std::string list;
    for (const auto& [n, e] : names) {
      if (v == n) {
        out = e;
        return true;
      }
      list += (list.empty() ? "" : ", ") + std::string(n);
    }
    fail(key, "expected one of " + list + ", got \"" + v + "\"");
  }

  template <class T>
  void require(const std::string& key, T& out) {
    if (!get(key, out)) throw JsonError(file_, pointer(key), "required field is missing");
  }

  // A nested object, or nullopt when absent.
  std::optional<Fields> object(const std::string& key) {
    seen_.insert(key);
    auto it = j_.find(key);
    if (it == j_.end() || it->is_null()) return std::nullopt;
    return Fields(*it, file_, pointer(key));
  }

  // The raw value (for polymorphic fields), marked as read.
  const nlohmann::json* raw(const std::string& key) {
    seen_.insert(key);
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }

  // Throws at the first key that no get/require/object/raw call asked for, listing the known keys.
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (seen_.count(it.key())) continue;
      std::string list;
      for (const std::string& k : seen_) list += (list.empty() ? "" : ", ") + k;
      throw JsonError(file_, pointer(it.key()), "unknown key (known: " + list + ")");
    }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw JsonError(file_, key.empty() ? pointer_ : pointer(key), message);
  }
  // An error at element `index` of the array field `key`.
  [[noreturn]] void fail(const std::string& key, std::size_t index, const std::string& message) const {
    throw JsonError(file_, pointer(key) + "/" + std::to_string(index), message);
  }

 private:
  const nlohmann::json& j_;
  std::string file_;
  std::string pointer_;
  std::set<std::string> seen_;
};

// Parses a JSON document from text, turning syntax errors into JsonError naming the file
// and the byte offset.
inline nlohmann::json parse(const std::string& text, const std::string& file) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range (1e99999)
    throw JsonError(file, "", std::string("not valid JSON: ") + e.what());
  }
}

// Reads and parses a JSON file; a missing file, one that is not a regular file of at most
// files::kMaxFileBytes (a FIFO would block), or bad syntax is a JsonError naming the file.
inline nlohmann::json read_file(const std::string& path) {
  std::string text, why;
  if (!files::read_regular(path, &text, &why))
    throw JsonError(path, "", why.substr(path.size() + 2));  // why = "path: reason"
  return parse(text, path);
}

}  // namespace tof::json
