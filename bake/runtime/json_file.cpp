#include "bake/runtime/json_file.h"

#include <cmath>

#include "bake/runtime/errors.h"
#include "bake/runtime/file_io.h"

namespace fs = std::filesystem;

namespace aobake {

nlohmann::json distanceToJson(float d) {
  if (std::isinf(d)) return "inf";
  return d;
}

float distanceFromJson(const nlohmann::json& j, const std::string& where) {
  if (j.is_string() && j.get<std::string>() == "inf") return INFINITY;
  if (j.is_number()) {
    double d = j.get<double>();
    if (d > 0 && std::isfinite(d)) return float(d);
  }
  throw InputError(where + ": distance must be a positive number or \"inf\"");
}

std::string relativePathString(const fs::path& p, const fs::path& base) {
  std::error_code ec;
  fs::path a = fs::weakly_canonical(fs::absolute(p, ec), ec);
  fs::path b = fs::weakly_canonical(fs::absolute(base.empty() ? fs::path(".") : base, ec), ec);
  fs::path r = a.lexically_relative(b);
  if (r.empty()) r = a;
  auto s = r.generic_u8string();
  return std::string(s.begin(), s.end());
}

nlohmann::json readJsonFile(const fs::path& file) {
  std::vector<uint8_t> bytes;
  try {
    bytes = readFileBytes(file);
  } catch (const std::exception& e) {
    throw InputError(pathString(file) + ": cannot read: " + e.what());
  }
  return parseJsonText(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), pathString(file));
}

nlohmann::json parseJsonText(std::string_view text, const std::string& name, int maxDepth) {
  try {
    return nlohmann::json::parse(text.begin(), text.end(), [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
      if (depth > maxDepth)
        throw InputError(name + ": invalid JSON: nested deeper than " + std::to_string(maxDepth) + " levels");
      return true;
    });
  } catch (const nlohmann::json::exception& e) {
    throw InputError(name + ": invalid JSON: " + e.what());
  }
}

}  // namespace aobake
