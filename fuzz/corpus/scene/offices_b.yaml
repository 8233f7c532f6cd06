# FLYBO OFFICES B stand-in (thesis Table 3.1; box and start from DESIGN §8), generated
# deterministically by sim/scene_generators.cpp from the seed below.
name: offices_b
description: "four office levels of 3 m joined by stairwells at alternating ends, an atrium void, desks and industrial equipment"
mesh:
  generator: offices_b
  seed: 1
  parameters:
    clutter: 1.0
box:
  min: [-4.0, -10.0, 0.0]
  max: [4.0, 10.0, 12.0]
start: {x: -2.0, y: 0.0, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
