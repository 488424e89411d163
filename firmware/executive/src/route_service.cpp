// The route planner as the cycle's service (firmware/executive/route_service.hpp).
#include "firmware/executive/route_service.hpp"

namespace firmware::executive {

RouteService::RouteService(const ivpf::route::RouteParameters& params, const ivpf::Model& model, std::uint64_t seed)
    : params_{params},
      model_{model},
      seed_{seed},
      request_{std::make_unique<ivpf::route::PlanRequest>()},
      route_{std::make_unique<ivpf::route::Route>()} {}

RouteService::~RouteService() = default;

void RouteService::make_planner() {
  if (!planner_) planner_ = std::make_unique<ivpf::route::RoutePlanner>();
}

bool RouteService::plan_next(cycle::ControlCycle& cc) {
  if (!cc.pop_plan_request(*request_)) return false;
  make_planner();
  stats_ = planner_->plan(params_, model_, *request_, seed_, *route_);
  return true;
}

}  // namespace firmware::executive
