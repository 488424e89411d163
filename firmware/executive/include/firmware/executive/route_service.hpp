#pragma once
// firmware::executive::RouteService: the route planner as the cycle's service (docs/route.md).
// It takes a stall's request from the ControlCycle, plans it with ivpf::route::RoutePlanner and keeps the
// answer until it is delivered. ivpf-fw runs it in a thread of its own and delivers each answer
// at once; the simulator runs it between cycles and delivers after the configured planner latency
// of scene time, so that a run is the same on every machine. Heap: the request and route buffers
// at construction, the planner at the first request (or make_planner()); no exceptions from plan_next() or deliver()
// besides std::bad_alloc making the planner.
#include <cstdint>
#include <memory>

#include "firmware/cycle/control_cycle.hpp"
#include "ivpf/route/route.hpp"

namespace firmware::executive {

class RouteService {
 public:
  // `params` and `model` must outlive the service; `seed` picks the planner's random sequence.
  RouteService(const ivpf::route::RouteParameters& params, const ivpf::Model& model, std::uint64_t seed);
  RouteService(const RouteService&) = delete;
  RouteService& operator=(const RouteService&) = delete;
  RouteService(RouteService&&) = delete;
  RouteService& operator=(RouteService&&) = delete;
  ~RouteService();

  // Makes the planner now rather than at the first request (ivpf-fw, before its cycle starts).
  void make_planner();
  // Takes the cycle's pending request, if there is one, and plans it: true when one was planned.
  // request(), route() and stats() then describe it until the next plan.
  bool plan_next(cycle::ControlCycle& cc);
  // Hands the last plan's route (count 0: none found) to the cycle; false when its queue is full.
  bool deliver(cycle::ControlCycle& cc) noexcept { return cc.deliver_route(*route_); }

  [[nodiscard]] const ivpf::route::PlanRequest& request() const noexcept { return *request_; }
  [[nodiscard]] const ivpf::route::Route& route() const noexcept { return *route_; }
  [[nodiscard]] const ivpf::route::PlanStats& stats() const noexcept { return stats_; }

 private:
  const ivpf::route::RouteParameters& params_;
  const ivpf::Model& model_;
  std::uint64_t seed_;
  std::unique_ptr<ivpf::route::RoutePlanner> planner_;
  std::unique_ptr<ivpf::route::PlanRequest> request_;
  std::unique_ptr<ivpf::route::Route> route_;
  ivpf::route::PlanStats stats_{};
};

}  // namespace firmware::executive
