// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormones/concurrent_transport.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hormodular {

namespace {
// Communications due within this of a control tick happen at that tick (the tick times are
// products of integers and the control period, the communication times sums of periods).
constexpr double kTimeSlack = 1e-9;
}  // namespace

ConcurrentTransport::ConcurrentTransport(std::size_t modules, HormoneLinks& links)
    : period_(links.settings().commPeriod) {
  const TransportSettings& settings = links.settings();
  if (!(period_ > 0)) throw Error("the communication period must be positive");
  // Drawn in module order, clocks first: the same seed gives the same clocks whatever the transport.
  for (std::size_t i = 0; i < modules; ++i) {
    const double ppm = settings.driftPpm * (2 * links.drawUniform() - 1);
    rate_.push_back(1 + ppm * 1e-6);
  }
  for (std::size_t i = 0; i < modules; ++i)
    phase_.push_back(settings.randomPhase ? links.drawUniform() * period_ : 0.0);
  clockAt_.assign(modules, 0.0);
  realAt_.assign(modules, 0.0);
  localStep_.assign(modules, 0);
}

bool ConcurrentTransport::later(const InFlight& a, const InFlight& b) {
  return a.arrival != b.arrival ? a.arrival > b.arrival : a.order > b.order;
}

double ConcurrentTransport::fireTime(std::size_t module) const {
  const double target = phase_[module] + static_cast<double>(localStep_[module]) * period_;
  return realAt_[module] + (target - clockAt_[module]) / rate_[module];
}

double ConcurrentTransport::localTime(std::size_t module, double time) const {
  return clockAt_[module] + (time - realAt_[module]) * rate_[module];
}

std::optional<ConcurrentTransport::Due> ConcurrentTransport::next(double until) const {
  std::optional<Due> due;
  double when = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < rate_.size(); ++i)
    if (const double t = fireTime(i); t < when) {
      when = t;
      due = Due{i, t};
    }
  if (!due || due->time > until + kTimeSlack) return std::nullopt;
  return due;
}

void ConcurrentTransport::deliverBefore(double time, HormoneLinks& links, std::vector<ModulePorts>& ports,
                                        const std::vector<std::optional<FailureMode>>& failure) {
  while (!inFlight_.empty() && inFlight_.front().arrival < time) {
    std::pop_heap(inFlight_.begin(), inFlight_.end(), later);
    InFlight h = std::move(inFlight_.back());
    inFlight_.pop_back();
    const auto& now = links.wiring().at(h.fromModule, h.fromConnector);
    if (!now || now->module != h.toModule || failure[static_cast<std::size_t>(h.toModule)])
      continue;  // unbolted on the way
    auto& input = ports[static_cast<std::size_t>(h.toModule)][code(h.toConnector)].input;
    input.push_back(h.hormone);
    input.back().arrivedAt = localTime(static_cast<std::size_t>(h.toModule), h.arrival);
    links.traced({stepContaining(h.arrival), h.fromModule, h.fromConnector, h.toModule, h.toConnector, h.hormone});
  }
}

void ConcurrentTransport::send(int module, double time, HormoneLinks& links, ModulePorts& ports) {
  const TransportSettings& settings = links.settings();
  for (Connector c : kAllConnectors) {
    auto& output = ports[code(c)].output;
    if (const auto& connection = links.wiring().at(module, c)) {
      const double loss = links.lossOn(module, c);
      for (const Hormone& h : output) {
        links.notePayload(h);
        if (loss > 0 && links.drawUniform() < loss) continue;
        const int copies = settings.duplicate > 0 && links.drawUniform() < settings.duplicate ? 2 : 1;
        for (int copy = 0; copy < copies; ++copy) {
          const double delay = settings.latencyMs > 0 ? settings.latencyMs * 1e-3 * (0.5 + links.drawUniform()) : 0.0;
          inFlight_.push_back({time + delay, sent_++, module, c, connection->module, connection->remote, h});
          std::push_heap(inFlight_.begin(), inFlight_.end(), later);
        }
      }
    }
    output.clear();
  }
}

void ConcurrentTransport::setClockPpm(std::size_t module, double ppm, double now) {
  clockAt_[module] = localTime(module, now);
  realAt_[module] = now;
  rate_[module] = 1 + ppm * 1e-6;
}

long ConcurrentTransport::stepContaining(double time) const {
  return static_cast<long>(std::floor(time / period_ + kTimeSlack));
}

long ConcurrentTransport::firstStepFrom(double time) const {
  return static_cast<long>(std::ceil(time / period_ - kTimeSlack));
}

}  // namespace hormodular
