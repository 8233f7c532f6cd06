# FLYBO FACILITY C stand-in (thesis Table 3.1; box and start from DESIGN §8), generated
# deterministically by sim/scene_generators.cpp from the seed below.
name: facility_c
description: "five connected industrial rooms on two levels (a mezzanine in the main hall): tanks, pumps, headers, a control room"
mesh:
  generator: facility_c
  seed: 1
  parameters:
    clutter: 1.0
box:
  min: [-19.0, -11.0, 0.0]
  max: [19.0, 11.0, 6.0]
start: {x: -14.0, y: 0.0, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
