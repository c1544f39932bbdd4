#include "formats/bake_report.h"

#include "bake/runtime/errors.h"
#include "formats/file_util.h"

namespace fs = std::filesystem;

namespace aobake {

GltfLoadOptions recordedLoadOptions(const nlohmann::json& report) {
  GltfLoadOptions lo;
  lo.uvSet = report.at("uvSet").get<int>();
  const nlohmann::json& p = report.at("parameters");
  lo.allowExternal = p.value("allowExternal", false);
  if (p.contains("ignoreExtensions")) lo.ignoreExtensions = p["ignoreExtensions"].get<std::vector<std::string>>();
  return lo;
}

}  // namespace aobake
