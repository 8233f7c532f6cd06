# FLYBO OFFICES A stand-in (thesis Table 3.1; box and start from DESIGN §8), generated
# deterministically by sim/scene_generators.cpp from the seed below.
name: offices_a
description: "two rooms joined by a corridor; one is a furnished open-plan office (desks, chairs, computers, lockers, printer)"
mesh:
  generator: offices_a
  seed: 1
  parameters:
    clutter: 1.0
box:
  min: [-11.0, -14.0, 0.0]
  max: [11.0, 14.0, 3.4]
start: {x: 0.0, y: 10.0, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
