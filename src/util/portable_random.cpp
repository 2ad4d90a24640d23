// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/portable_random.hpp"

#include <stdexcept>
#include <string>

namespace hormodular {

std::uint64_t PortableRandom::next() {
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t PortableRandom::below(std::uint64_t bound) {
  if (bound == 0) throw std::invalid_argument("PortableRandom::below(0)");
  const std::uint64_t threshold = (0 - bound) % bound;  // 2^64 mod bound: reject the uneven tail
  for (;;)
    if (const std::uint64_t r = next(); r >= threshold) return r % bound;
}

int PortableRandom::below(int bound) {
  if (bound <= 0) throw std::invalid_argument("PortableRandom::below(" + std::to_string(bound) + ")");
  return static_cast<int>(below(static_cast<std::uint64_t>(bound)));
}

}  // namespace hormodular
