// SPDX-License-Identifier: GPL-3.0-or-later
// A robot with more than 8 joints needs the second board: driving it through one board must be
// refused, not reported as "2 boards" while joints 8-15 never move (issue 12).
#include <gtest/gtest.h>

#include "hormodular/board/emulated_board.hpp"
#include "hormodular/error.hpp"
#include "hormodular/serial/serial_backend.hpp"

namespace hormodular {
namespace {

TEST(SecondBoard, ARobotThatNeedsAMissingSecondBoardIsRefused) {
  EmulatedBoards one({HORMODULAR_MASTER_ELF});
  try {
    SerialBackend board(one.ptyPath(), 9, SerialOptions{0.004});
    FAIL() << "a 9-joint robot was accepted by a single board";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the robot has 9 joints, but no second board answers the master"),
              std::string::npos)
        << e.what();
  }
}

TEST(SecondBoard, TwoBoardsAnswerForJoints8To15) {
  EmulatedBoards two({HORMODULAR_MASTER_ELF, HORMODULAR_SLAVE_ELF});
  SerialBackend board(two.ptyPath(), 16, SerialOptions{0.004});
  EXPECT_TRUE(board.secondBoardAnswers());
  EXPECT_EQ(board.status(true).angles[0], 90);
}

}  // namespace
}  // namespace hormodular
