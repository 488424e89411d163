// firmware::cycle::apply_joint_limits: the bus file's limits tighten the table's, never loosen it.
#include <array>
#include <string>

#include "firmware/cycle/config.hpp"
#include "result_text.hpp"

#include <CppUTest/TestHarness.h>

TEST_GROUP(JointLimitOverrides){};

TEST(JointLimitOverrides, GivenTighterLimitsThenTheyReplaceTheTablesAndLooserOnesAreRefusedByKey) {
  const kinematics::Model table = kinematics::j2n6s200();
  kinematics::Model robot = table;
  std::array<hal::DriveLimits, kinematics::kDof> o{};
  o[1].has_max_speed = true;
  o[1].max_speed = 0.3;
  o[0].has_position = true;  // joint 1 is continuous: it may be given a range
  o[0].lower = 1.0;
  o[0].upper = 5.0;
  std::string err;
  CHECK_TEXT(passed(firmware::cycle::apply_joint_limits(o, robot), err), err.c_str());
  DOUBLES_EQUAL(0.3, robot.limits[1].max_speed, 0.0);
  CHECK_FALSE(robot.limits[0].continuous);
  DOUBLES_EQUAL(1.0, robot.limits[0].lower, 0.0);
  DOUBLES_EQUAL(5.0, robot.limits[0].upper, 0.0);
  DOUBLES_EQUAL(table.limits[2].lower, robot.limits[2].lower, 0.0);  // the others as the table has them
  // Loosening is refused, naming the key, and nothing changes.
  kinematics::Model again = table;
  std::array<hal::DriveLimits, kinematics::kDof> bad{};
  bad[3].has_max_speed = true;
  bad[3].max_speed = table.limits[3].max_speed + 0.1;
  CHECK_FALSE(passed(firmware::cycle::apply_joint_limits(bad, again), err));
  CHECK_TEXT(err.rfind("nodes.joint_4.max_speed: ", 0) == 0, err.c_str());
  CHECK_TEXT(err.find("may only be tightened") != std::string::npos, err.c_str());
  DOUBLES_EQUAL(table.limits[3].max_speed, again.limits[3].max_speed, 0.0);
  bad = {};
  bad[2].has_position = true;  // joint 3: 19..341 deg in the table
  bad[2].lower = 0.1;
  bad[2].upper = 3.0;
  CHECK_FALSE(passed(firmware::cycle::apply_joint_limits(bad, again), err));
  CHECK_TEXT(err.rfind("nodes.joint_3.position_lower: 0.1 rad is below the table's", 0) == 0, err.c_str());
  bad[2].lower = 1.0;
  bad[2].upper = 6.2;
  CHECK_FALSE(passed(firmware::cycle::apply_joint_limits(bad, again), err));
  CHECK_TEXT(err.rfind("nodes.joint_3.position_upper: 6.2 rad is above the table's", 0) == 0, err.c_str());
  DOUBLES_EQUAL(table.limits[2].upper, again.limits[2].upper, 0.0);
}
