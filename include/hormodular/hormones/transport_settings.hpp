// SPDX-License-Identifier: GPL-3.0-or-later
// How hormones travel between modules (lock step, or concurrent with loss, copies, latency, drift)
// and what a delivery trace reports of each hormone.
#pragma once

#include <cstdint>

#include "hormodular/hormones/hormone.hpp"
#include "hormodular/robot/timing.hpp"
#include "hormodular/topology/connector.hpp"

namespace hormodular {

// How hormones travel between modules and how the modules' clocks run.
struct TransportSettings {
  double loss = 0;           // probability that a hormone is lost, 0..1
  double duplicate = 0;      // probability that a hormone arrives twice, 0..1
  double latencyMs = 0;      // mean delay; each hormone takes between 0.5 and 1.5 times this
  double driftPpm = 0;       // each module's clock runs fast or slow by up to this (uniform)
  bool randomPhase = false;  // each module starts its communication period at a random time in it
  std::uint64_t seed = 1;
  bool forceConcurrent = false;  // concurrent even when all of the above are ideal (clock events)
  // Lock-step only: every module program runs on a thread of its own; the threads meet at a
  // barrier around each communication and each control step, and hormones still go through the
  // controller's ports (the bus). Same results as one thread.
  bool threads = false;
  double commPeriod = kDefaultCommunicationPeriod;  // s, t_comm (the period of a module whose clock is exact)

  bool concurrent() const {
    return forceConcurrent || loss > 0 || duplicate > 0 || latencyMs > 0 || driftPpm > 0 || randomPhase;
  }
};

struct DeliveredHormone {
  long step = 0;
  int fromModule = 0;
  Connector fromConnector = Connector::Front;
  int toModule = 0;
  Connector toConnector = Connector::Front;
  Hormone hormone;
};

}  // namespace hormodular
