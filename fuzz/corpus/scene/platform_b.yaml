# FLYBO PLATFORM B stand-in (thesis Table 3.1; box and start from DESIGN §8), generated
# deterministically by sim/scene_generators.cpp from the seed below.
name: platform_b
description: "tall outdoor platform on four legs: decks at 8 m and 16 m, stair towers, moonpool, derrick, crane, living quarters"
mesh:
  generator: platform_b
  seed: 1
  parameters:
    clutter: 1.0
box:
  min: [-12.0, -10.0, 0.0]
  max: [12.0, 10.0, 25.0]
start: {x: 7.0, y: -7.0, z: 1.2, yaw: 0.0}
resolution: 0.2
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
