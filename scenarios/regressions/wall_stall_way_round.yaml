# Written by ivpf-sim (sim::write_scenario); numbers are exact (%.17g).
name: "wall_stall_way_round"
description: "sweep scene 1 (seed 1, family wall): the field stalls 20 cm short, 5 mm from the wall; the way round (docs/route.md) plans over it and arrives"
robot:
  start_rad: [4.7996554429844061, 2.9234264970905022, 0.99483767363676789, 4.1887902047863905, 1.4398966328953218, 1.3089969389957472]
  hand: fine
target:
  position: [0.44998328515586422, 0.057970558234578126, 0.37328863416279168]
  tolerance: 0.01
obstacles:
  - name: "wall"
    id: 1
    type: box
    position: [0.33375874568706621, -0.096940862671719752, 0.43972723796654628]
    orientation: [0.88534175812104277, -0, 0.18326100151709548, 0.42730010139256014]
    size: [0.01, 0.21625508582180517, 0.21625508582180517]
    velocity: [0, 0, 0]
metrics:
  obstacle_a: "wall"
simulation:
  duration: 15
  control_rate: 250
  plant_rate: 1000
  max_accel: 4
  settle_time: 0
planner:
  parameters: tuned
  rrt_time: 0.29999999999999999
  rrt_seed: 1
  rrt_clearance: 0.0050000000000000001
