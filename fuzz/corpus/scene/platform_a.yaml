# FLYBO PLATFORM A stand-in (thesis Table 3.1; box and start from DESIGN §8), generated
# deterministically by sim/scene_generators.cpp from the seed below.
name: platform_a
description: "outdoor industrial platform: ground and decks at 3 m and 6 m, stairs, gratings, tanks, pumps, pipes"
mesh:
  generator: platform_a
  seed: 1
  parameters:
    clutter: 1.0
box:
  min: [-8.0, -12.0, 0.0]
  max: [8.0, 12.0, 9.0]
start: {x: 0.0, y: 5.0, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo_wide
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
