// SPDX-License-Identifier: GPL-3.0-or-later
// The concurrent transport (TransportSettings::concurrent()): every module runs on its own clock
// (drift in ppm, a random phase of its communication period); each hormone is sent when its module
// communicates and arrives after a latency, or twice, or never (all drawn from the links' seed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "hormones/hormone_links.hpp"

namespace hormodular {

class ConcurrentTransport {
 public:
  // Draws every module's clock, then every module's phase, in module order.
  ConcurrentTransport(std::size_t modules, HormoneLinks& links);

  struct Due {
    std::size_t module = 0;
    double time = 0;  // s, real time
  };
  // The module that communicates next and when, if that is no later than `until`.
  std::optional<Due> next(double until) const;
  // Every hormone that arrives before `time` goes into its receiver's input buffer, unless the
  // link was unbolted on the way or the receiver failed. One sent at this very moment (latency 0) is
  // read at the receiver's next communication, as in lock-step.
  void deliverBefore(double time, HormoneLinks& links, std::vector<ModulePorts>& ports,
                     const std::vector<std::optional<FailureMode>>& failure);
  // The module's output buffers onto the wires at `time`.
  void send(int module, double time, HormoneLinks& links, ModulePorts& ports);
  // After the module communicated (or would have, had it not failed).
  void stepDone(std::size_t module) { ++localStep_[module]; }

  // A module's clock reads clockAt + (t − realAt)·rate at real time t; it communicates when its
  // clock reads phase + k·t_comm (its step k).
  double localTime(std::size_t module, double time) const;
  long localStep(std::size_t module) const { return localStep_[module]; }
  // The module's clock from `now` on.
  void setClockPpm(std::size_t module, double ppm, double now);

  // Real time in communication periods of an exact clock: the step `time` falls in, and the first
  // step that begins at or after it.
  long stepContaining(double time) const;
  long firstStepFrom(double time) const;

 private:
  struct InFlight {
    double arrival = 0;
    std::uint64_t order = 0;  // ties in arrival keep the sending order
    int fromModule = 0;
    Connector fromConnector = Connector::Front;
    int toModule = 0;
    Connector toConnector = Connector::Front;
    Hormone hormone;
  };
  static bool later(const InFlight& a, const InFlight& b);
  double fireTime(std::size_t module) const;

  double period_;
  double latencyS_, duplicate_;
  std::vector<double> rate_, clockAt_, realAt_, phase_;
  std::vector<long> localStep_;
  std::vector<InFlight> inFlight_;  // a heap on (arrival, order)
  std::uint64_t sent_ = 0;
};

}  // namespace hormodular
