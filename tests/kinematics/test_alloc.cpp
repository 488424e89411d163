// The per-cycle kinematics (FK of every frame + the 7 Jacobians the controller needs: a point on
// each link 1..6 and the tool) never touches the heap.
#include <array>
#include <cstdio>

#include "alloc_counter.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "random_config.hpp"

#include <CppUTest/TestHarness.h>

using namespace kinematics;

TEST_GROUP(KinematicsAllocations) {
  Model model = j2n6s200();
};

// Given the model, the scratch and the configurations prepared up front, when FK and all seven
// Jacobians run for 1000 configurations under an allocation counter, then nothing is allocated.
TEST(KinematicsAllocations, FkAndAllJacobiansAllocateNothing) {
  if (!ivpf::test::alloc_counting_available()) {
    UT_PRINT("allocation counting unavailable in this environment (valgrind?): not asserted");
    return;
  }
  test::RandomConfigs gen(model, 101);
  std::array<JointVector, 1000> configs;
  for (auto& q : configs) {
    q = gen.next();
  }
  const Vec3 offset(0.01, -0.02, 0.03);  // a point on each link, in the link frame
  Data data;
  std::array<Jacobian, kDof + 1> jacs;
  double checksum = 0.0;
  ivpf::test::AllocStats stats;
  {
    ivpf::test::AllocScope scope;
    for (const JointVector& q : configs) {
      forward_kinematics(model, q, data);
      for (int link = 1; link <= kDof; ++link) {
        point_jacobian(data, link, data.frames[static_cast<std::size_t>(link)] * offset,
                       jacs[static_cast<std::size_t>(link - 1)]);
      }
      tool_jacobian(data, jacs[kDof]);
      checksum += jacs[kDof](0, 0) + jacs[0](1, 0);
    }
    stats = scope.stats();
  }
  std::printf("\n  FK + 7 Jacobians x %zu: %llu allocations (checksum %g)\n", configs.size(),
              static_cast<unsigned long long>(stats.allocations), checksum);
  CHECK_EQUAL(0U, stats.allocations);
  CHECK_EQUAL(0U, stats.bytes);
}
