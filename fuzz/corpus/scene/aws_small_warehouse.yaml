# AWS RoboMaker small warehouse (MIT-0; scenes/meshes/ATTRIBUTION.md), collision meshes merged
# and roofed: sealed as is, no caps. A smaller WAREHOUSE (14 x 21 x 10 m instead of 40 x 20 x 12).
# Box = the mesh extent rounded outwards; start from the shared scene README.
name: aws_small_warehouse
description: "AWS RoboMaker small warehouse (real mesh): shelving and boxes in a roofed hall, WAREHOUSE-like"
mesh:
  obj: meshes/aws_small_warehouse.obj
box:
  min: [-7.0, -10.5, -0.1]
  max: [7.0, 10.5, 10.15]
start: {x: 0.0, y: 0.0, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
