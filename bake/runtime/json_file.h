// JSON files of the pipeline (NAME.bake.json, layouts, manifests): the ray distance (JSON has no
// infinity, so an unbounded D is the string "inf"), paths relative to a file's folder, and reading with
// a nesting limit. nlohmann/json is header-only: the run-time library needs it only to build.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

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

}  // namespace aobake
