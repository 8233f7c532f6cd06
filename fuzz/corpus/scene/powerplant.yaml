# FLYBO POWERPLANT stand-in (thesis Table 3.1; box and start from DESIGN §8), generated
# deterministically by sim/scene_generators.cpp from the seed below.
name: powerplant
description: "tall open power-plant site: boiler house, turbine hall, chimney, tanks, open steel structure, pipe bridge, conveyor"
mesh:
  generator: powerplant
  seed: 1
  parameters:
    clutter: 1.0
box:
  min: [-16.5, -15.5, 0.0]
  max: [16.5, 15.5, 26.0]
start: {x: -8.0, y: 8.0, z: 1.2, yaw: 0.0}
resolution: 0.2
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
