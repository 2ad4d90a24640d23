// SPDX-License-Identifier: GPL-3.0-or-later
// The firmware's command parser, built for the host.
#include "parser.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

struct Recorder {
  std::vector<std::string> events;
  hm_actions actions{};
  Recorder() {
    actions.ctx = this;
    actions.set_all = [](void* c, const uint8_t a[HM_SERVOS]) {
      std::string e = "all";
      for (int i = 0; i < HM_SERVOS; ++i) e += " " + std::to_string(a[i]);
      static_cast<Recorder*>(c)->events.push_back(e);
    };
    actions.set_joint = [](void* c, uint8_t j, uint8_t a) {
      static_cast<Recorder*>(c)->events.push_back("joint " + std::to_string(j) + " " + std::to_string(a));
    };
    actions.relay = [](void* c, const uint8_t* b, uint8_t n) {
      std::string e = "relay";
      for (int i = 0; i < n; ++i) e += " " + std::to_string(b[i]);
      static_cast<Recorder*>(c)->events.push_back(e);
    };
    actions.toggle_led = [](void* c) { static_cast<Recorder*>(c)->events.push_back("led"); };
    actions.status = [](void* c) { static_cast<Recorder*>(c)->events.push_back("status"); };
  }
};

class Parser : public ::testing::Test {
 protected:
  void SetUp() override { hm_parser_init(&parser); }
  void feed(std::initializer_list<int> bytes, uint16_t gapMs = 0) {
    for (int b : bytes) {
      hm_parser_feed(&parser, static_cast<uint8_t>(b), now, &recorder.actions);
      now = static_cast<uint16_t>(now + gapMs);
    }
  }
  hm_parser parser{};
  Recorder recorder;
  uint16_t now = 1000;
};

TEST_F(Parser, EveryCommand) {
  feed({0x50, 0, 10, 20, 30, 90, 150, 170, 180});
  feed({0x51, 3, 45});
  feed({0x52, 3, 0x51, 1, 99});
  feed({0x5F});
  feed({0x53});
  EXPECT_EQ(recorder.events, (std::vector<std::string>{"all 0 10 20 30 90 150 170 180", "joint 3 45", "relay 81 1 99",
                                                       "led", "status"}));
  EXPECT_EQ(parser.rejected, 0);
}

TEST_F(Parser, DataBytesThatLookLikeCommandsAreData) {
  feed({0x51, 2, 0x5F});  // angle 95 is also the LED command byte
  EXPECT_EQ(recorder.events, (std::vector<std::string>{"joint 2 95"}));
}

TEST_F(Parser, OutOfRangeJointOrAngleIsRejected) {
  feed({0x51, 8, 10});
  feed({0x51, 2, 181});
  feed({0x50, 0, 0, 0, 0, 0, 0, 0, 200});
  EXPECT_TRUE(recorder.events.empty());
  EXPECT_EQ(parser.rejected, 3);
  feed({0x51, 7, 180});
  EXPECT_EQ(recorder.events, (std::vector<std::string>{"joint 7 180"}));
}

TEST_F(Parser, OversizedRelayIsSkippedWholeAndRejected) {
  feed({0x52, HM_RELAY_MAX + 1});
  for (int i = 0; i < HM_RELAY_MAX + 1; ++i) feed({0x5F});  // payload, not LED toggles
  feed({0x5F});
  EXPECT_EQ(recorder.events, (std::vector<std::string>{"led"}));
  EXPECT_EQ(parser.rejected, 1);
  feed({0x52, 0});
  EXPECT_EQ(parser.rejected, 2);
}

TEST_F(Parser, ACommandCutShortTimesOutAndTheParserResynchronises) {
  feed({0x50, 90, 90, 90});  // cut short
  now = static_cast<uint16_t>(now + HM_TIMEOUT_MS + 1);
  feed({0x5F});
  EXPECT_EQ(recorder.events, (std::vector<std::string>{"led"}));
  EXPECT_EQ(parser.timeouts, 1);
  // Slow but steady bytes are fine.
  feed({0x51, 1, 2}, HM_TIMEOUT_MS - 1);
  EXPECT_EQ(recorder.events.back(), "joint 1 2");
}

TEST_F(Parser, BytesOutsideTheCommandRangeAreIgnoredWhileIdle) {
  feed({0x00, 0xFF, 0x4F, 0x60, 0x5F});
  EXPECT_EQ(recorder.events, (std::vector<std::string>{"led"}));
  feed({0x54});  // a command byte nobody defined
  EXPECT_EQ(parser.rejected, 1);
}

TEST_F(Parser, TimeoutSurvivesTheClockWrapping) {
  now = 65530;
  feed({0x51, 4}, 3);
  feed({60});
  EXPECT_EQ(recorder.events, (std::vector<std::string>{"joint 4 60"}));
}

TEST(PulseMapping, MatchesTheArduinoServoLibrary) {
  EXPECT_EQ(hm_pulse_us(0), 544u);
  EXPECT_EQ(hm_pulse_us(90), 1472u);
  EXPECT_EQ(hm_pulse_us(180), 2400u);
  EXPECT_EQ(hm_pulse_us(1), 554u);  // 544 + 1856/180, truncated as Arduino's map() does
}

}  // namespace
