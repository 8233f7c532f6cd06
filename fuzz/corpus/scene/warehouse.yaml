# FLYBO WAREHOUSE stand-in (thesis Table 3.1; box and start from DESIGN §8), generated
# deterministically by sim/scene_generators.cpp from the seed below.
name: warehouse
description: "large warehouse: pallet racks around a central void, a mezzanine over two offices, a loading area"
mesh:
  generator: warehouse
  seed: 1
  parameters:
    clutter: 1.0
box:
  min: [-20.0, -10.0, 0.0]
  max: [20.0, 10.0, 12.0]
start: {x: 0.0, y: 0.0, z: 1.2, yaw: 0.0}
resolution: 0.2
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
