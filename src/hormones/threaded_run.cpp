// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormones/threaded_run.hpp"

#include <algorithm>
#include <atomic>
#include <barrier>
#include <deque>
#include <mutex>
#include <thread>

#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormones/dry_run.hpp"

namespace hormodular {

namespace {

class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) {}
  // False (and the hormone is lost) when the queue is full.
  bool push(const Hormone& h) {
    std::lock_guard lock(mutex_);
    if (items_.size() >= capacity_) return false;
    items_.push_back(h);
    return true;
  }
  std::vector<Hormone> drain() {
    std::lock_guard lock(mutex_);
    std::vector<Hormone> all(items_.begin(), items_.end());
    items_.clear();
    return all;
  }

 private:
  std::mutex mutex_;
  std::deque<Hormone> items_;
  std::size_t capacity_;
};

}  // namespace

ThreadedOutcome runProtocolThreaded(const RobotPtr& robot, const ModuleProgramSetup& setup, std::size_t queueCapacity) {
  const int n = robot->moduleCount();
  const auto count = static_cast<size_t>(n);
  // The bus: queues[module][connector], filled by the neighbour, emptied by the module.
  std::vector<std::vector<std::unique_ptr<BoundedQueue>>> queues(count);
  for (auto& ports : queues)
    for (int c = 0; c < kConnectorCount; ++c) ports.push_back(std::make_unique<BoundedQueue>(queueCapacity));
  std::vector<ModuleStatus> published(count);  // written by module i's thread only, read between steps
  std::atomic<std::size_t> dropped{0};
  std::atomic<bool> stop{false};
  std::barrier<> meet(n + 1);  // the module threads and this one

  std::vector<std::thread> threads;
  for (int i = 0; i < n; ++i)
    threads.emplace_back([&, i] {
      // What this module's thread alone holds: its program, its ports, what its connectors are bolted to.
      auto program = makeModuleProgram(setup);
      ModulePorts ports;
      const ModuleDescription& self = robot->module(i);
      ModuleSensors sensors;
      sensors.orientation = self.orientation;
      for (long step = 0;; ++step) {
        meet.arrive_and_wait();  // step starts: last step's hormones are all in the queues
        if (stop.load()) break;
        for (Connector c : kAllConnectors) ports[code(c)].input = queues[static_cast<size_t>(i)][code(c)]->drain();
        meet.arrive_and_wait();  // everyone has read: sending now cannot mix with this step's input
        program->communicate(ports, ModuleClock{step, 0, 0, std::nullopt}, sensors);
        for (Connector c : kAllConnectors) {
          auto& output = ports[code(c)].output;
          if (const auto& link = self.at(c))
            for (const Hormone& h : output)
              if (!queues[static_cast<size_t>(link->module)][code(link->remote)]->push(h)) ++dropped;
          output.clear();
        }
        published[static_cast<size_t>(i)] = program->status();
        meet.arrive_and_wait();  // step done
      }
    });

  ThreadedOutcome result;
  result.threads = n;
  ProtocolOutcome& outcome = result.protocol;
  outcome.protocol = setup.protocol;
  std::vector<std::optional<long>> parameterSteps(count);
  std::optional<long> idsKnown;
  DryRunWatch watch(count, setup.gaits != nullptr, dryRunQuietSteps(*robot), dryRunStepLimit(*robot));
  for (long k = 0;; ++k) {
    meet.arrive_and_wait();
    meet.arrive_and_wait();
    meet.arrive_and_wait();
    bool allIds = true;
    for (size_t i = 0; i < count; ++i) {
      const ModuleStatus& s = published[i];
      if (s.discoveredStep && !parameterSteps[i]) parameterSteps[i] = *s.discoveredStep;
      allIds = allIds && s.localId;
    }
    if (allIds && !idsKnown) idsKnown = k;
    if (!watch.goOn(k, published)) break;
  }
  outcome.keySteps = watch.keySteps();
  outcome.settled = watch.settled();
  stop = true;
  meet.arrive_and_wait();
  for (auto& t : threads) t.join();
  result.dropped = dropped.load();

  outcome.modules = published;
  nameHeads(outcome);
  const auto& steps = setup.gaits ? parameterSteps : outcome.keySteps;
  if (std::all_of(steps.begin(), steps.end(), [](const auto& s) { return s.has_value(); }))
    outcome.discoveryCompleteStep = **std::max_element(steps.begin(), steps.end());
  if (!outcome.settled) outcome.discoveryCompleteStep.reset();
  if (outcome.discoveryCompleteStep && idsKnown) outcome.discoverySteps = *outcome.discoveryCompleteStep - *idsKnown;
  return result;
}

}  // namespace hormodular
