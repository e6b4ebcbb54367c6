// graph.json: the scene graph as the CLI writes it (format in docs/file-formats.md, "graph.json").
#pragma once

#include <nlohmann/json.hpp>

#include "graph/scene_graph.h"

namespace relnav {

nlohmann::json graph_to_json(const SceneGraph& g, const Vocabulary& vocab);
// Throws std::runtime_error naming the first malformed field.
SceneGraph graph_from_json(const nlohmann::json& j, const Vocabulary& vocab);

}  // namespace relnav
