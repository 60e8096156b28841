// JSON form of the render settings (the rig file's "render" object, meta.json).
// Keys mirror the struct fields; a missing key keeps the in-class default.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "sim/render/render.h"

namespace tof::render {

// Every field, with enums as strings: brdf "gltf" | "lambertian".
nlohmann::json settings_to_json(const RenderSettings& s);

// Reads settings from a JSON object. Missing keys keep their defaults; the result is then
// checked by validate(). Throws std::invalid_argument whose message names `where` and the JSON
// pointer of the offending key: "rig.json: /render/transient/bins: expected an integer, got
// \"x\"", "rig.json: /render/spp_: unknown key (known: width, height, ...)". `pointer` is the
// pointer of `j` itself inside its file ("" for the root).
RenderSettings settings_from_json(const nlohmann::json& j, const std::string& where = "settings",
                                  const std::string& pointer = "");

// "uniform" | "khr_spot" | "cosine_power": the JSON name of an emitter profile.
const char* profile_name(scene::Emitter::Profile p);

// Same for the camera-emitter fallback; profile "uniform" | "khr_spot" | "cosine_power",
// baseline_m a 3-array in camera-frame metres.
nlohmann::json emitter_settings_to_json(const CameraEmitterSettings& s);
CameraEmitterSettings emitter_settings_from_json(const nlohmann::json& j, const std::string& where = "settings",
                                                 const std::string& pointer = "");

// nlohmann ADL hooks (from_json reports locations relative to the given object).
void to_json(nlohmann::json& j, const RenderSettings& s);
void from_json(const nlohmann::json& j, RenderSettings& s);

}  // namespace tof::render
