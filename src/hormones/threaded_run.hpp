// SPDX-License-Identifier: GPL-3.0-or-later
// `discover --threads`: every module program runs on a thread of its own and the modules exchange
// hormones only through bounded queues, one per receiving port (the bus). The threads meet at a
// barrier between the phases of a communication step (read the ports, then communicate and send),
// so the run is the lock-step protocol: it must give the keys and step counts the one-thread run
// gives. Nothing is shared between the threads but the queues; the main thread only reads each
// module's published status between steps.
#pragma once

#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"

namespace hormodular {

// Hormones one port's queue holds; a full queue drops what arrives (counted in the outcome).
inline constexpr std::size_t kPortQueueCapacity = 16;

struct ThreadedOutcome {
  ProtocolOutcome protocol;
  std::size_t dropped = 0;  // hormones that found their queue full
  int threads = 0;
};

ThreadedOutcome runProtocolThreaded(const RobotPtr& robot, const ModuleProgramSetup& setup,
                                    std::size_t queueCapacity = kPortQueueCapacity);

}  // namespace hormodular
