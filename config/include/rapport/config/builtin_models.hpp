// The trained models of config/models, compiled in: what an empty
// [cues] models_dir means (see learning::load_face_model).
#pragma once

#include <optional>
#include <string_view>

#include "rapport/config/builtin_rules.hpp"

namespace rapport::config {

// A file by its path under config/models ("pose/model.yml").
std::optional<std::string_view> builtin_model_file(std::string_view path) noexcept;

}  // namespace rapport::config
