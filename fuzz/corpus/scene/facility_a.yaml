# FLYBO FACILITY A stand-in (thesis Table 3.1; box and start from DESIGN §8), generated
# deterministically by sim/scene_generators.cpp from the seed below.
name: facility_a
description: "one plant room dense with tanks, pumps, a pipe header, cable trays, a duct and risers"
mesh:
  generator: facility_a
  seed: 1
  parameters:
    clutter: 1.0
box:
  min: [-6.0, -7.0, 0.0]
  max: [6.0, 7.0, 6.0]
start: {x: -3.0, y: 5.5, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
