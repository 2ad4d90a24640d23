// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormones/tree_program.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

namespace hormodular {

namespace {

constexpr std::uint64_t kSubtreeTag = 0x5375627472656531;  // distinct starting values per kind of hash
constexpr std::uint64_t kRootTag = 0x526f6f7454726565;
constexpr std::uint64_t kCentreTag = 0x43656e7472653031;
constexpr std::uint64_t kBicentreTag = 0x4269636e74726532;
constexpr std::uint64_t kKeyTag = 0x4b65795472656533;
constexpr std::uint64_t kFreeSlot = 0x46726565536c6f74;

// splitmix64's finaliser: a fixed, well-mixing function of 64 bits.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t combine(std::uint64_t h, std::uint64_t v) {
  return mix(h ^ mix(v));
}

// An orientation as a number: its rotation matrix entries in base 3.
std::uint64_t orientationCode(const Orientation& o) {
  const Rotation r = o.rotation();
  std::uint64_t code = 0;
  for (const auto& row : r.m)
    for (int v : row) code = code * 3 + static_cast<std::uint64_t>(v + 1);
  return code;
}

}  // namespace

namespace tree_protocol {
GaitTable::Key rootKey() {
  return mix(kKeyTag) >> 16;
}
GaitTable::Key childKey(GaitTable::Key parent, Connector parentConnector, Connector ownConnector, int rotation) {
  std::uint64_t h = combine(kKeyTag, parent);
  h = combine(h, static_cast<std::uint64_t>(code(parentConnector)));
  h = combine(h, static_cast<std::uint64_t>(code(ownConnector)));
  h = combine(h, static_cast<std::uint64_t>(rotation));
  return h >> 16;  // 48 bits: exact in a gait table's numbers
}
std::uint16_t childPhase(std::uint16_t parent, double lagDeg) {
  const auto step = static_cast<long>(std::lround(lagDeg / 360.0 * 65536.0));
  return static_cast<std::uint16_t>((static_cast<long>(parent) + step) & 0xffff);
}
}  // namespace tree_protocol

TreeProgram::TreeProgram(const ModuleProgramSetup& setup) : setup_(setup) {}

ModuleStatus TreeProgram::status() const {
  ModuleStatus s;
  s.localId = localId_;
  if (localId_) {
    s.role = root_             ? ModuleRole::Head
             : usedCount_ == 1 ? ModuleRole::Leg
             : usedCount_ >= 3 ? ModuleRole::Shoulder
                               : ModuleRole::Limb;
  }
  s.configuration = signature_;
  s.key = key_;
  s.discoveredStep = discoveredStep_;
  s.parameters = gait_.parameters();
  s.gait = gait_.origin();
  s.isHead = root_;
  s.orientationTrusted = imuTrusted_;
  s.rulePlace = place_;
  return s;
}

void TreeProgram::communicate(ModulePorts& ports, const ModuleClock& clock, const ModuleSensors& sensors) {
  imu_ = sensors.orientation;
  imuTrusted_ = sensors.orientationTrusted;
  readPings(ports, clock.step);
  if (localId_) {
    // A branch is what its connector last said: hormones lost or late leave the last word standing.
    for (Connector c : kAllConnectors) {
      if (!links_[code(c)]) continue;
      for (const Hormone& h : ports[code(c)].input)
        if (const auto* subtree = std::get_if<SubtreeHormone>(&h.payload))
          branches_[code(c)] = Branch{subtree->hash, subtree->height};
    }
    // Out of each used connector: our side, once every other used connector has told us its side.
    for (Connector out : kAllConnectors) {
      if (!links_[code(out)]) continue;
      int height = 0;
      bool complete = true;
      for (Connector c : kAllConnectors) {
        if (c == out || !links_[code(c)]) continue;
        if (!branches_[code(c)])
          complete = false;
        else
          height = std::max(height, branches_[code(c)]->height + 1);
      }
      if (complete)
        ports[code(out)].output.push_back({out, SubtreeHormone{sideHash(out), static_cast<std::uint16_t>(height)}});
    }
    findRoot(ports);
    if (!root_) followTreeHead(ports);
  }
  for (Connector c : kAllConnectors) ports[code(c)].output.push_back({c, PingHormone{imu_}});
  gait_.communicate(ports, clock, setup_.linkLatency);
  for (auto& port : ports) port.input.clear();
  setParameters(clock);
}

// A connector is used from the first ping heard on it until kLinkTimeoutSteps steps pass without
// one (the neighbour is gone, or has failed); what it said about its side goes with it.
void TreeProgram::readPings(const ModulePorts& ports, long step) {
  if (step < 1) return;  // the first pings are sent in step 0 and arrive for step 1
  const auto heard = readPingLinks(ports, imu_);
  for (Connector c : kAllConnectors) {
    auto& link = links_[code(c)];
    if (const auto& ping = heard[code(c)]) {
      if (!link || link->remote != ping->remote || link->rotation != ping->rotation) branches_[code(c)].reset();
      link = ping;
      lastPing_[code(c)] = step;
    } else if (link && step - lastPing_[code(c)] >= kLinkTimeoutSteps) {
      link.reset();
      branches_[code(c)].reset();
    }
  }
  usedCount_ =
      static_cast<int>(std::count_if(links_.begin(), links_.end(), [](const auto& l) { return l.has_value(); }));
  localId_ = localIdOf(links_);
}

// The canonical hash of this module's side of the tree as seen through `excluded` (the whole
// tree rooted here when nullopt): per connector, free or (remote connector, rotation, branch hash).
std::uint64_t TreeProgram::sideHash(std::optional<Connector> excluded) const {
  std::uint64_t h = excluded ? combine(kSubtreeTag, static_cast<std::uint64_t>(code(*excluded))) : kRootTag;
  for (Connector c : kAllConnectors) {
    if (c == excluded) continue;
    const auto& link = links_[code(c)];
    if (!link) {
      h = combine(h, kFreeSlot);
      continue;
    }
    std::uint64_t slot =
        combine(static_cast<std::uint64_t>(code(link->remote)), static_cast<std::uint64_t>(link->rotation));
    h = combine(h, combine(slot, branches_[code(c)]->hash));
  }
  return h;
}

void TreeProgram::findRoot(ModulePorts& ports) {
  root_ = false;
  for (Connector c : kAllConnectors)
    if (links_[code(c)] && !branches_[code(c)]) return;  // not every branch is known yet
  // Branch depths: edges from here to the farthest module through each connector.
  std::optional<Connector> deepest;
  int first = 0, second = 0;
  for (Connector c : kAllConnectors) {
    if (!branches_[code(c)]) continue;
    const int depth = branches_[code(c)]->height + 1;
    if (depth > first) {
      second = first;
      first = depth;
      deepest = c;
    } else if (depth > second) {
      second = depth;
    }
  }
  std::uint64_t signature = 0;
  if (first == second) {  // the one centre (also a single module)
    signature = combine(kCentreTag, sideHash(std::nullopt));
    root_ = true;
  } else if (first == second + 1) {  // one of two centres; the other is across `deepest`
    const Link& other = *links_[code(*deepest)];
    const int otherRotation = relativeRotation(other.remote, other.remoteOrientation, imu_).value_or(0);
    const auto mine = std::tuple{sideHash(*deepest), code(*deepest), links_[code(*deepest)]->rotation};
    const auto theirs = std::tuple{branches_[code(*deepest)]->hash, code(other.remote), otherRotation};
    const auto [low, high] = std::minmax(mine, theirs);
    signature = combine(
        combine(combine(combine(combine(combine(kBicentreTag, std::get<0>(low)), std::get<1>(low)), std::get<2>(low)),
                        std::get<0>(high)),
                std::get<1>(high)),
        std::get<2>(high));
    root_ = std::tuple_cat(mine, std::tuple{orientationCode(imu_)}) <
            std::tuple_cat(theirs, std::tuple{orientationCode(other.remoteOrientation)});
  }
  if (!root_) return;
  signature_ = signature;
  key_ = tree_protocol::rootKey();
  defaultPhase_ = 0;
  RulePlace place;
  place.root = true;
  place.children = usedCount_;
  place.subtreeHeight = first;
  place.orientation = imu_;
  place_ = place;
  for (Connector c : kAllConnectors)
    if (links_[code(c)]) ports[code(c)].output.push_back({c, TreeHeadHormone{signature, *key_, defaultPhase_}});
}

void TreeProgram::followTreeHead(ModulePorts& ports) {
  for (Connector in : kAllConnectors) {
    if (!links_[code(in)]) continue;
    for (const Hormone& h : ports[code(in)].input) {
      const auto* head = std::get_if<TreeHeadHormone>(&h.payload);
      if (!head) continue;
      const Link& parent = *links_[code(in)];
      signature_ = head->signature;
      key_ = tree_protocol::childKey(head->senderKey, parent.remote, in, parent.rotation);
      place_ = childPlace(in);
      defaultPhase_ = tree_protocol::childPhase(head->defaultPhase, rule().evaluate(*place_).lagDeg);
      for (Connector out : kAllConnectors)
        if (out != in && links_[code(out)])
          ports[code(out)].output.push_back({out, TreeHeadHormone{*signature_, *key_, defaultPhase_}});
      return;
    }
  }
}

// What this module's place is when its parent is across `in` (the connector the TreeHead came through).
RulePlace TreeProgram::childPlace(Connector in) const {
  const Link& parent = *links_[code(in)];
  RulePlace place;
  place.children = usedCount_ - 1;
  for (Connector c : kAllConnectors)
    if (c != in && branches_[code(c)])
      place.subtreeHeight = std::max(place.subtreeHeight, branches_[code(c)]->height + 1);
  place.restHeight = branches_[code(in)] ? branches_[code(in)]->height + 1 : 1;
  place.parentConnector = parent.remote;
  place.ownConnector = in;
  place.rotation = parent.rotation;
  place.orientation = imu_;
  return place;
}

const ModuleRule& TreeProgram::rule() const {
  const ModuleRule* everywhere = ruleOf(*setup_.gaitModel);
  return everywhere ? *everywhere : *setup_.defaultRule;
}

void TreeProgram::setParameters(const ModuleClock& clock) {
  if (!signature_ || !key_) return;
  if (!setup_.gaits) return;  // discovery only
  const bool ruleEverywhere = ruleOf(*setup_.gaitModel) != nullptr;
  const auto entry = ruleEverywhere ? std::nullopt : setup_.gaits->find(*signature_, *key_);
  if (entry) {
    gait_.set(*setup_.gaitModel, entry->params, entry->frequency, GaitOrigin::Table, clock);
  } else if (place_ && (ruleEverywhere || (setup_.defaultGait && !setup_.gaits->tables.count(*signature_)))) {
    const ModuleRule& r = rule();
    const OscillatorParams params =
        ruleParams(*setup_.gaitModel, r.evaluate(*place_), phaseFromWire(defaultPhase_) * 180.0 / std::numbers::pi);
    gait_.set(*setup_.gaitModel, params, r.frequencyHz(), ruleEverywhere ? GaitOrigin::Rule : GaitOrigin::Default,
              clock);
  } else {
    gait_.clear();  // no gait for this module of the configuration found: hold still
    return;
  }
  if (!discoveredStep_) discoveredStep_ = clock.step;
}

double TreeProgram::control(const ModuleClock& clock, const ModuleSensors& sensors) {
  return gait_.control(clock, sensors);
}

}  // namespace hormodular
