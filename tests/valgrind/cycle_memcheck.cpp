// A few thousand control cycles against the in-memory HAL, run under valgrind memcheck by ctest
// (label valgrind): read the joint bus and the obstacle feed, build the step input, ivpf::step,
// write the command, and let a first-order plant and two moving obstacles close the loop. memcheck
// must report no invalid access, no use of uninitialised values and no leak.
//
// Until the firmware's cycle class lands on main this is the cycle path of docs/reliability.md
// (hal -> kinematics -> ivpf -> hal); the firmware's ControlCycle is to be driven here once it is.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hal/memory.hpp"
#include "ivpf/controller.hpp"
#include "kinematics/model.hpp"

namespace {

ivpf::geometry::Shape to_shape(const hal::Obstacle& o) {
  using namespace ivpf::geometry;
  const Vec3 c(o.position_m[0], o.position_m[1], o.position_m[2]);
  const Eigen::Quaterniond q(o.orientation_wxyz[0], o.orientation_wxyz[1], o.orientation_wxyz[2],
                             o.orientation_wxyz[3]);
  switch (o.shape) {
    case hal::ObstacleShape::kCapsule: {
      const Vec3 axis = q.normalized() * Vec3(0.0, 0.0, o.size_m[1]);
      return Capsule{c - axis, c + axis, o.size_m[0]};
    }
    case hal::ObstacleShape::kBox: {
      Box b;
      b.center = c;
      b.rotation = q.normalized().toRotationMatrix();
      b.half_extents = Vec3(o.size_m[0], o.size_m[1], o.size_m[2]);
      return b;
    }
    case hal::ObstacleShape::kSphere:
    default:
      return Sphere{c, o.size_m[0]};
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int cycles = argc > 1 ? std::atoi(argv[1]) : 3000;
  constexpr double kDt = 0.004;  // 250 Hz
  constexpr std::uint64_t kDtUs = 4000;

  ivpf::Model model;
  if (const hal::Result<> made = ivpf::make_model(kinematics::j2n6s200(), ivpf::tuned(), model); !made) {
    std::fprintf(stderr, "make_model: %s\n", made.message().c_str());
    return 1;
  }
  ivpf::Data data;
  ivpf::StepInput in;
  ivpf::StepOutput out;

  hal::ManualClock clock(1000);
  hal::MemoryJointBus bus;
  hal::MemoryObstacleFeed feed;
  const double start[hal::kJoints] = {4.8, 2.9, 1.0, 4.2, 1.4, 1.3};
  for (int j = 0; j < hal::kJoints; ++j) {
    auto& f = bus.feedback.joints[static_cast<std::size_t>(j)];
    f.position_rad = start[j];
    f.state = hal::DriveState::kOperationEnabled;
    f.fresh = true;
  }
  feed.list.count = 3;
  feed.list.items[0] = {1, hal::ObstacleShape::kSphere, {0.3, -0.3, 0.4}, {0.0, 0.05, 0.0}, {0.06, 0.0, 0.0}, {1, 0, 0, 0}, 0};
  feed.list.items[1] = {2, hal::ObstacleShape::kCapsule, {-0.2, -0.4, 0.3}, {0.02, 0.0, 0.0}, {0.04, 0.1, 0.0}, {0.92388, 0.38268, 0, 0}, 0};
  feed.list.items[2] = {3, hal::ObstacleShape::kBox, {0.0, -0.6, 0.1}, {0.0, 0.0, 0.0}, {0.1, 0.05, 0.1}, {1, 0, 0, 0}, 0};
  in.target.position = ivpf::Vec3(0.2, -0.45, 0.35);

  int ok = 0;
  int limited = 0;
  double min_distance = INFINITY;
  for (int c = 0; c < cycles; ++c) {
    clock.advance(kDtUs);
    const std::uint64_t now = clock.now_us();
    for (auto& f : bus.feedback.joints) {
      f.stamp_us = now;
    }
    bus.feedback.stamp_us = now;
    for (int i = 0; i < feed.list.count; ++i) {
      auto& o = feed.list.items[static_cast<std::size_t>(i)];
      for (std::size_t k = 0; k < 3; ++k) {
        o.position_m[k] += o.velocity_m_s[k] * kDt;
      }
      o.stamp_us = now;
    }
    feed.list.stamp_us = now;
    ++feed.list.sequence;
    if (c % 500 == 250) {  // the target moves now and then: new transients
      in.target.position.x() = -in.target.position.x();
    }

    hal::JointBusFeedback fb;
    hal::ObstacleList list;
    if (!bus.read(fb) || !feed.read(list)) {
      std::fprintf(stderr, "cycle %d: hal read failed\n", c);
      return 1;
    }
    for (int j = 0; j < hal::kJoints; ++j) {
      in.q[j] = fb.joints[static_cast<std::size_t>(j)].position_rad;
    }
    in.num_obstacles = list.count;
    for (int i = 0; i < list.count; ++i) {
      const auto& o = list.items[static_cast<std::size_t>(i)];
      auto& dst = in.obstacles[static_cast<std::size_t>(i)];
      dst.shape = to_shape(o);
      dst.velocity = ivpf::Vec3(o.velocity_m_s[0], o.velocity_m_s[1], o.velocity_m_s[2]);
      dst.id = o.id;
    }
    ivpf::step(model, data, in, out);
    ok += out.status == ivpf::StepStatus::kOk ? 1 : 0;
    limited += out.limits_mask != 0 ? 1 : 0;
    min_distance = std::fmin(min_distance, out.min_distance);

    hal::JointCommand cmd;
    for (int j = 0; j < hal::kJoints; ++j) {
      cmd.velocity_rad_s[static_cast<std::size_t>(j)] = out.qdot[j];
    }
    bus.write(cmd);
    for (int j = 0; j < hal::kJoints; ++j) {  // first-order plant: the drives track the command
      auto& f = bus.feedback.joints[static_cast<std::size_t>(j)];
      f.velocity_rad_s = bus.command.velocity_rad_s[static_cast<std::size_t>(j)];
      f.position_rad += f.velocity_rad_s * kDt;
    }
  }
  std::printf("cycle_memcheck: %d cycles, %d ok, %d speed/position limited, min distance %.4f m, d0 %.4f m\n",
              cycles, ok, limited, min_distance, out.d0);
  return ok == cycles ? 0 : 1;
}
