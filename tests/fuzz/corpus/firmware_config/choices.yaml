# The controller's choices in their one spelling (firmware/parameter_yaml.hpp), the flags, the
# speed cap in degrees, and the safety and route sections through the same reader.
can: vcan0
target: {position: [0.45, 0.0, 0.4]}
ivpf:
  parameter_set: paper
  orientation: point_at_target
  angular_law: rotation_vector
  theta_rob_tar_origin: obstacle_point
  tangential: false
  vpf: false
  max_joint_speed_deg: 15
safety:
  enabled: true
  evade: 1
route:
  enabled: false
