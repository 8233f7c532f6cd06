# FLYBO OFFICES C stand-in (thesis Table 3.1; box and start from DESIGN §8), generated
# deterministically by sim/scene_generators.cpp from the seed below.
name: offices_c
description: "large two-level office: corridor, about 23 furnished rooms (offices, meeting rooms, kitchens, lockers, showers), lobby staircase"
mesh:
  generator: offices_c
  seed: 1
  parameters:
    clutter: 1.0
box:
  min: [-15.0, -8.0, 0.0]
  max: [15.0, 8.0, 7.4]
start: {x: 4.0, y: -3.0, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
