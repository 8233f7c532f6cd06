# AWS RoboMaker bookstore (MIT-0; scenes/meshes/ATTRIBUTION.md): furnished rooms, OFFICES A-like.
# No floor or ceiling of its own: caps at z = 0 and 3.3 close it (shared scene README); the box
# spans the mesh extent in x, y and the caps in z.
name: aws_bookstore
description: "AWS RoboMaker bookstore (real mesh): furnished shop rooms with shelves and tables, OFFICES A-like"
mesh:
  obj: meshes/aws_bookstore.obj
box:
  min: [-7.91, -7.3, 0.0]
  max: [7.81, 7.33, 3.3]
caps: {floor: 0.0, ceiling: 3.3}
start: {x: 0.0, y: 0.0, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
