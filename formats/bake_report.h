// JSON helpers for reports (NAME.bake.json, manifests): the ray distance (JSON has no infinity, so
// an unbounded D is the string "inf"), and paths relative to the report's folder.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "formats/gltf_reader.h"

namespace aobake {

nlohmann::json distanceToJson(float d);
// Accepts a number or "inf"; throws InputError naming `where` otherwise.
float distanceFromJson(const nlohmann::json& j, const std::string& where);

// `p` relative to folder `base` (generic form, UTF-8), or absolute when no relative path exists.
std::string relativePathString(const std::filesystem::path& p, const std::filesystem::path& base);

// Reads a JSON file; throws InputError "FILE: invalid JSON: ..." or "FILE: cannot read".
nlohmann::json readJsonFile(const std::filesystem::path& file);

// JSON text parsed with a nesting limit (error messages print members, and code recursive over a document
// must not meet a million nested brackets). Throws InputError "NAME: invalid JSON: ...".
constexpr int kMaxJsonFileDepth = 64;
nlohmann::json parseJsonText(std::string_view text, const std::string& name, int maxDepth = kMaxJsonFileDepth);

// How a NAME.bake.json's block is read again (the reference, preview): its recorded UV set, and the
// --allow-external and --ignore-extension choices the bake was made with (parameters allowExternal,
// ignoreExtensions; absent = off).
GltfLoadOptions recordedLoadOptions(const nlohmann::json& report);

}  // namespace aobake
