// SPDX-License-Identifier: GPL-3.0-or-later
// The random numbers of the library (random robots, the concurrent transport's losses and
// clocks, module power-on phases): the same seed gives the same numbers on every platform.
#pragma once

#include <cstdint>

namespace hormodular {

// splitmix64 with an unbiased bounded draw: fully specified, unlike std::uniform_int_distribution,
// whose output differs between standard libraries.
class PortableRandom {
 public:
  explicit PortableRandom(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  // Uniform in [0, bound); bound > 0.
  std::uint64_t below(std::uint64_t bound);
  int below(int bound);

 private:
  std::uint64_t state_;
};

}  // namespace hormodular
