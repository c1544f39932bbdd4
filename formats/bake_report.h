// Bake reports (NAME.bake.json) as the glTF side reads them again; the JSON helpers (distances, relative
// paths, reading with a nesting limit) are bake/runtime/json_file.h (included).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "bake/runtime/json_file.h"
#include "formats/gltf_reader.h"

namespace aobake {

// How a NAME.bake.json's block is read again (the reference, preview): its recorded UV set, and the
// --allow-external and --ignore-extension choices the bake was made with (parameters allowExternal,
// ignoreExtensions; absent = off).
GltfLoadOptions recordedLoadOptions(const nlohmann::json& report);

}  // namespace aobake
