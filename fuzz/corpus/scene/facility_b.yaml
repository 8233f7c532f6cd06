# FLYBO FACILITY B stand-in (thesis Table 3.1; box and start from DESIGN §8), generated
# deterministically by sim/scene_generators.cpp from the seed below.
name: facility_b
description: "two plant rooms joined by a door: tanks, pumps, pipes crossing the dividing wall, cable trays"
mesh:
  generator: facility_b
  seed: 1
  parameters:
    clutter: 1.0
box:
  min: [-9.5, -8.5, 0.0]
  max: [9.5, 8.5, 4.6]
start: {x: -7.5, y: 5.5, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
