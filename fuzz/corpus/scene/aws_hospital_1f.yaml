# AWS RoboMaker hospital, one floor, walls/floors/ceilings only (MIT-0; scenes/meshes/ATTRIBUTION.md):
# many rooms on one level, OFFICES C-like. Caps at z = 0 and 3.0 (shared scene README).
# The README's suggested start (0, 0, 1.2) lies 4.5 cm from a wall (inside it, by the
# back-face test), so the start is moved 1.1 m along +y to the nearest point with at least
# 1 m clearance; from there the whole floor (3227 m^3 at 0.2 m) is reachable and sealed.
name: aws_hospital_1f
description: "AWS RoboMaker hospital ground floor (real mesh): many rooms and corridors on one level, OFFICES C-like"
mesh:
  obj: meshes/aws_hospital_1f.obj
box:
  min: [-12.58, -35.08, 0.0]
  max: [12.57, 21.98, 3.0]
caps: {floor: 0.0, ceiling: 3.0}
start: {x: 0.0, y: 1.1, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
