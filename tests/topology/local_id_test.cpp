// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/local_id.hpp"

#include <gtest/gtest.h>

#include "hormodular/error.hpp"

namespace hormodular {
namespace {

ConnectorLinks only(Connector local, Connector remote, int rotation) {
  ConnectorLinks links;
  links[code(local)] = ConnectorLink{remote, rotation};
  return links;
}

// The worked values of docs/spec.md §3.3.
TEST(LocalId, WorkedValuesOfTheSpec) {
  EXPECT_EQ(LocalId::fromLinks(only(Connector::Front, Connector::Back, 0)).value(), 83506u);
  EXPECT_EQ(LocalId::fromLinks(only(Connector::Back, Connector::Front, 0)).value(), 78896u);
  EXPECT_EQ(LocalId::fromLinks(only(Connector::Front, Connector::Back, 2)).value(), 83514u);
  EXPECT_EQ(LocalId::fromLinks(only(Connector::Left, Connector::Back, 3)).value(), 73694u);
  ConnectorLinks centre;
  centre[code(Connector::Right)] = ConnectorLink{Connector::Back, 3};
  centre[code(Connector::Back)] = ConnectorLink{Connector::Back, 1};
  centre[code(Connector::Left)] = ConnectorLink{Connector::Back, 1};
  EXPECT_EQ(LocalId::fromLinks(centre).value(), 31466u);
}

TEST(LocalId, FreeModuleIsAllSixteens) {
  EXPECT_EQ(LocalId::fromLinks({}).value(), 16u + 16u * 17 + 16u * 289 + 16u * 4913);
  EXPECT_EQ(LocalId::fromLinks({}).value(), 83520u);
}

TEST(LocalId, SeedCalculatorNotation) {
  EXPECT_EQ(LocalId::parse("(L,90), X, (R,270), X").value(), 82644u);
  EXPECT_EQ(LocalId::parse("X,(b,270),(B,90),(back,90)").value(), 31466u);
  EXPECT_EQ(LocalId::parse("(B,0), X, X, X").value(), 83506u);
}

// What the seed's IDcalculator.py accepted (docs/spec.md §4): outer brackets, spaces anywhere, rotation
// codes.
TEST(LocalId, SeedCalculatorInputsAsItAcceptedThem) {
  EXPECT_EQ(LocalId::parse("((L,90), X, (R, 270), X)").value(), 82644u);
  EXPECT_EQ(LocalId::parse(" ( ( L , 90 ) ,X,( R ,270) , X ) ").value(), 82644u);
  EXPECT_EQ(LocalId::parse("(B,1), X, X, X").value(), 83510u);
  EXPECT_EQ(LocalId::parse("(L,1), X, (R,3), X").value(), 82644u);
  EXPECT_EQ(LocalId::parse("(X,X,X,X)").value(), 83520u);
}

TEST(LocalId, MixedRotationCodesAndAnglesAreAmbiguous) {
  try {
    LocalId::parse("(L,1), X, (R,270), X");
    FAIL() << "accepted a code beside an angle";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ambiguous rotations"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("entry 1 writes 1 (a code, 90 degrees?) and entry 3 writes 270"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(LocalId::parse("(L,45), X, X, X"), Error);
  EXPECT_THROW(LocalId::parse("(L,4), X, X, X"), Error);
  EXPECT_THROW(LocalId::parse("((L,90), X, X)"), Error);
}

TEST(LocalId, DecodeIsTheInverseOfParse) {
  EXPECT_EQ(LocalId::fromValue(82644).describe(), "(L,90), X, (R,270), X");
  EXPECT_EQ(LocalId::fromValue(31466).describe(), "X, (B,270), (B,90), (B,90)");
  for (std::uint32_t v = 0; v < kLocalIdCount; v += 97) {
    const LocalId id = LocalId::fromValue(v);
    EXPECT_EQ(LocalId::parse(id.describe()), id) << v;
    EXPECT_EQ(LocalId::fromLinks(id.links()), id) << v;
  }
}

TEST(LocalId, UsedConnectors) {
  EXPECT_EQ(LocalId::fromValue(31466).usedConnectors(), 3);
  EXPECT_EQ(LocalId::fromValue(83506).usedConnectors(), 1);
}

TEST(LocalId, BadDescriptionsAreRejectedWithTheEntry) {
  auto message = [](const std::string& text) {
    try {
      LocalId::parse(text);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("X, X, X").find("expected 4 entries"), std::string::npos);
  EXPECT_NE(message("(Q,90), X, X, X").find("unknown connector"), std::string::npos);
  EXPECT_NE(message("(L,45), X, X, X").find("neither an angle (0, 90, 180, 270) nor a code (0..3)"), std::string::npos);
  EXPECT_NE(message("(L,ninety), X, X, X").find("not a whole number"), std::string::npos);
  EXPECT_NE(message("(L,90, X, X, X").find("unbalanced"), std::string::npos);
  EXPECT_NE(message("(L,90)), X, X, X").find("unbalanced parentheses in \"(L,90)), X, X, X\": a \")\" closes nothing"),
            std::string::npos);
  EXPECT_NE(message("((B,1)), X, X, X").find("nested parentheses in \"((B,1)), X, X, X\""), std::string::npos);
  EXPECT_NE(message("X, Y, X, X").find("entry 2 (right)"), std::string::npos);
  EXPECT_THROW(LocalId::fromValue(kLocalIdCount), Error);
}

}  // namespace
}  // namespace hormodular
