// SPDX-License-Identifier: GPL-3.0-or-later
#include <iostream>

#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/topology/local_id.hpp"

namespace hormodular::cli {

void registerIdCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("id", "Compute a module's local ID from its connectors (the seed's IDcalculator)");
  sub->footer(
      "DESCRIPTION lists the four local connectors in the order front, right, back, left; each is X\n"
      "(free) or (C,rotation): the remote connector C (F, R, B or L) and the mating rotation in degrees\n"
      "(0, 90, 180, 270) or as a code (0..3). Outer brackets and spaces are allowed, as in the seed's\n"
      "IDcalculator.py. Example: hormodular id \"(L,90), X, (R,270), X\"   prints 82644");
  auto description = std::make_shared<std::string>();
  auto decode = std::make_shared<long long>(-1);
  sub->add_option("description", *description, "Connector description, e.g. \"(L,90), X, (R,270), X\"");
  addNumberOption(sub, "--decode", *decode, NumberRule::wholeBetween(0, kLocalIdCount - 1),
                  "Print the description of a local ID instead");
  sub->callback([description, decode, sub] {
    if (*decode >= 0 && !description->empty()) throw Error("give either a description or --decode ID, not both");
    if (sub->count("--decode")) {
      if (*decode < 0) throw Error("--decode: a local ID is not negative");
      std::cout << LocalId::fromValue(static_cast<std::uint32_t>(*decode)).describe() << "\n";
      return;
    }
    if (description->empty()) throw Error("give a connector description or --decode ID (see --help)");
    std::cout << LocalId::parse(*description).value() << "\n";
  });
}

}  // namespace hormodular::cli
