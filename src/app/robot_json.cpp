// SPDX-License-Identifier: GPL-3.0-or-later
#include "app/robot_json.hpp"

namespace hormodular::app {

nlohmann::json robotJson(const RobotDescription& robot) {
  nlohmann::json modules = nlohmann::json::array();
  for (const auto& m : robot.modules()) {
    nlohmann::json connections = nlohmann::json::array();
    for (const auto& c : m.connections)
      if (c)
        connections.push_back({{"connector", name(c->local)},
                               {"module", c->module},
                               {"remote_connector", name(c->remote)},
                               {"rotation", c->rotation}});
    modules.push_back({{"index", m.index},
                       {"local_id", m.localId.value()},
                       {"orientation", {m.orientation.roll, m.orientation.pitch, m.orientation.yaw}},
                       {"used_connectors", m.usedConnectors()},
                       {"connections", connections}});
  }
  return {{"name", robot.name()}, {"modules", modules}};
}

nlohmann::ordered_json rulePlaceJson(const RulePlace& place) {
  const auto connector = [](const std::optional<Connector>& c) {
    return c ? nlohmann::json(std::string(name(*c))) : nlohmann::json();
  };
  const Orientation& o = place.orientation;
  nlohmann::ordered_json j;
  j["root"] = place.root;
  j["children"] = place.children;
  j["subtree_height"] = place.subtreeHeight;
  j["rest_height"] = place.restHeight;
  j["parent_connector"] = connector(place.parentConnector);
  j["own_connector"] = connector(place.ownConnector);
  j["rotation"] = place.rotation;
  j["orientation"] = {o.roll, o.pitch, o.yaw};
  return j;
}

}  // namespace hormodular::app
