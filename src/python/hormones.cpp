// SPDX-License-Identifier: GPL-3.0-or-later
// Hormones and ports, for module programs written in Python.
#include <pybind11/operators.h>

#include "hormodular/hormones/module_program.hpp"
#include "python/core.hpp"

namespace hormodular::python {
namespace {

py::tuple orientationTuple(const Orientation& o) {
  return py::make_tuple(o.roll, o.pitch, o.yaw);
}
Orientation orientationOf(const std::tuple<int, int, int>& t) {
  return Orientation{std::get<0>(t), std::get<1>(t), std::get<2>(t)};
}

std::string hormoneRepr(const Hormone& h) {
  const std::string payload = payloadText(h);
  return "Hormone(" + typeName(h) + " from " + std::string(name(h.source)) + (payload.empty() ? "" : ": " + payload) +
         ")";
}

// The connector and the payloads a hormone carries.
void bindPayloads(py::module_& m) {
  py::enum_<Connector>(m, "Connector",
                       "A module's four connectors (docs/spec.md §2); wherever one is taken, \"front\" works too")
      .value("FRONT", Connector::Front)
      .value("RIGHT", Connector::Right)
      .value("BACK", Connector::Back)
      .value("LEFT", Connector::Left);
  py::class_<PingHormone>(m, "PingHormone", "Sent through every connector each step: the sender's IMU orientation")
      .def(py::init([](std::tuple<int, int, int> o) { return PingHormone{orientationOf(o)}; }),
           "sender_orientation"_a = std::tuple<int, int, int>{0, 0, 0})
      .def_property_readonly("sender_orientation",
                             [](const PingHormone& h) { return orientationTuple(h.senderOrientation); });
  py::class_<LegHormone>(m, "LegHormone", "Sent by legs and relayed towards the head (thesis protocol)")
      .def(py::init<>());
  py::class_<HeadHormone>(m, "HeadHormone", "Sent by the head towards the legs: configuration and limb (thesis)")
      .def(py::init([](int c, int d) {
             return HeadHormone{c, d};
           }),
           "configuration_id"_a = 0, "discriminator"_a = 0)
      .def_readonly("configuration_id", &HeadHormone::configurationId)
      .def_readonly("discriminator", &HeadHormone::discriminator);
  py::class_<SubtreeHormone>(m, "SubtreeHormone", "Tree protocol: the hash and height of the sender's side")
      .def(py::init([](std::uint64_t hash, std::uint16_t height) {
             return SubtreeHormone{hash, height};
           }),
           "hash"_a = 0, "height"_a = 0)
      .def_readonly("hash", &SubtreeHormone::hash)
      .def_readonly("height", &SubtreeHormone::height);
  py::class_<TreeHeadHormone>(m, "TreeHeadHormone", "Tree protocol: signature, sender's key, default-gait phase")
      .def(py::init([](std::uint64_t s, std::uint64_t k, std::uint16_t p) {
             return TreeHeadHormone{s, k, p};
           }),
           "signature"_a = 0, "sender_key"_a = 0, "default_phase"_a = 0)
      .def_readonly("signature", &TreeHeadHormone::signature)
      .def_readonly("sender_key", &TreeHeadHormone::senderKey)
      .def_readonly("default_phase", &TreeHeadHormone::defaultPhase);
  py::class_<PhaseHormone>(m, "PhaseHormone", "Coupled oscillators: the sender's phase in 1/65536 turns")
      .def(py::init([](std::uint16_t p) { return PhaseHormone{p}; }), "phase"_a = 0)
      .def_readonly("phase", &PhaseHormone::phase);
  py::class_<CustomHormone>(m, "CustomHormone",
                            "A message of your program's own: a type (0..255) and up to 16 bytes, as on the bus")
      .def(py::init([](int type, const py::bytes& data) {
             const std::string bytes = data;
             if (type < 0 || type > 255)
               throw py::value_error("CustomHormone: type must be 0..255, got " + std::to_string(type));
             if (bytes.size() > kMaxPayloadBytes)
               throw py::value_error("CustomHormone: a hormone carries at most 16 bytes, got " +
                                     std::to_string(bytes.size()));
             CustomHormone h;
             h.type = static_cast<std::uint8_t>(type);
             h.size = static_cast<std::uint8_t>(bytes.size());
             std::copy(bytes.begin(), bytes.end(), h.bytes.begin());
             return h;
           }),
           "type"_a, "data"_a = py::bytes())
      .def_readonly("type", &CustomHormone::type)
      .def_property_readonly("data", [](const CustomHormone& h) {
        return py::bytes(reinterpret_cast<const char*>(h.bytes.data()), h.size);
      });
}

// A hormone, a port's lists of them, the ports, and what a module program reads in communicate().
void bindPorts(py::module_& m) {
  py::class_<Hormone>(m, "Hormone", "A message between bolted connectors: where it left its sender, and what it says")
      .def(py::init([](py::handle source, HormonePayload payload) {
             return Hormone{connectorOf(source, "Hormone source"), std::move(payload), 0.0};
           }),
           "source"_a, "payload"_a)
      .def_readonly("source", &Hormone::source)
      .def_property_readonly("payload", [](const Hormone& h) { return h.payload; })
      .def_readonly("arrived_at", &Hormone::arrivedAt, "The receiver's clock when it arrived, s")
      .def_property_readonly("type", [](const Hormone& h) { return typeName(h); })
      .def(py::self == py::self)
      .def("__repr__", &hormoneRepr);
  // A port's hormones are handed out as copies (h = port.input[0], for h in port.input): a
  // reference into the list would change or dangle once the list is cleared or grows, and a
  // program may keep h. py::prepend(): these come before bind_vector's by-reference ones.
  auto hormoneList = py::bind_vector<std::vector<Hormone>>(m, "HormoneList");
  hormoneList.doc() = "A port's hormones: a list you read, clear() and append() to (reading gives copies)";
  hormoneList
      .def(
          "__getitem__",
          [](const std::vector<Hormone>& list, std::ptrdiff_t i) {
            const auto size = static_cast<std::ptrdiff_t>(list.size());
            if (i < 0) i += size;
            if (i < 0 || i >= size) throw py::index_error("HormoneList index out of range");
            return list[static_cast<size_t>(i)];
          },
          py::prepend())
      .def(
          "__iter__",
          [](const std::vector<Hormone>& list) {  // over a snapshot: the loop may clear or append
            py::list copies;
            for (const Hormone& h : list) copies.append(py::cast(h));
            return py::iter(copies);
          },
          py::prepend());
  py::class_<Port>(m, "Port", "One connector: hormones received since the last step, and hormones to send")
      .def_property_readonly(
          "input", [](Port& p) -> std::vector<Hormone>& { return p.input; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "output", [](Port& p) -> std::vector<Hormone>& { return p.output; },
          py::return_value_policy::reference_internal)
      .def(
          "send",
          [](Port& p, HormonePayload payload, py::handle source) {
            p.output.push_back(Hormone{connectorOf(source, "send"), std::move(payload), 0.0});
          },
          "payload"_a, "source"_a);
  py::class_<ModulePorts, std::shared_ptr<ModulePorts>>(
      m, "Ports", "A module's four ports, by connector (\"front\" or Connector.FRONT), in communicate()")
      .def(
          "__getitem__", [](ModulePorts& p, py::handle c) -> Port& { return p[code(connectorOf(c, "ports[…]"))]; },
          py::return_value_policy::reference_internal)
      .def("__len__", [](const ModulePorts&) { return kConnectorCount; });
  py::class_<ModuleClock>(m, "ModuleClock", "A module's clock: its communication step, time (s) and control period (s)")
      .def_readonly("step", &ModuleClock::step)
      .def_readonly("time", &ModuleClock::time)
      .def_readonly("dt", &ModuleClock::dt)
      .def_readonly("start_phase", &ModuleClock::startPhase);
  py::class_<ModuleSensors>(m, "ModuleSensors", "What a module's own sensors read (degrees, deg/s, its own frame)")
      .def_readonly("joint_angle", &ModuleSensors::jointAngleDeg)
      .def_readonly("joint_velocity", &ModuleSensors::jointVelocityDegS)
      .def_property_readonly("orientation", [](const ModuleSensors& s) { return orientationTuple(s.orientation); })
      .def_readonly("orientation_trusted", &ModuleSensors::orientationTrusted)
      .def_readonly("imu_live", &ModuleSensors::imuLive)
      .def_readonly("gravity", &ModuleSensors::gravity)
      .def_readonly("angular_rate", &ModuleSensors::angularRateDegS);
  m.def("read_ping_links", [](const ModulePorts& ports, std::tuple<int, int, int> own) {
    py::list out;
    for (const auto& link : readPingLinks(ports, orientationOf(own)))
      out.append(
          link ? py::object(py::make_tuple(link->remote, link->rotation, orientationTuple(link->remoteOrientation)))
               : py::none());
    return out;
  });
  m.def("local_id_of_ports", [](const ModulePorts& ports, std::tuple<int, int, int> own) {
    return localIdOf(readPingLinks(ports, orientationOf(own))).value();
  });
}

}  // namespace

void bindHormones(py::module_& m) {
  bindPayloads(m);
  bindPorts(m);
}

}  // namespace hormodular::python
