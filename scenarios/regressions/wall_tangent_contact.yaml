# Issue 11's example: a wall between the tool and the target, found by a sweep. The field alone
# (ivpf-sim run --layers field) touches the wall at 0.48 s in tangential mode, approaching at
# 10 cm/s; the firmware without the safety layer (--layers firmware) freezes 19 cm short, the
# separation monitor holding the command at zero; with every layer (the default) the arm goes
# around the wall and arrives without contact.
name: wall_tangent_contact
robot:
  start_deg: [297.0585, 172.5187, 69.0950, 234.0174, 84.2977, 50.6345]
  hand: fine
target:
  position: [0.2384, -0.4508, 0.4004]
  tolerance: 0.01
obstacles:
  - name: O0
    type: box
    position: [0.1630, -0.4110, 0.4864]
    size: [0.0100, 0.2070, 0.2070]
    orientation: [0.9007, 0.0000, 0.3942, -0.1827]
  - name: O1
    type: sphere
    position: [0.2797, -0.4979, 0.5464]
    radius: 0.0600
simulation:
  duration: 12
