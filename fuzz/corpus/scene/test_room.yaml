# The small furnished room the test suite flies (tests/test_exploration_run.cpp): a 7 x 5 x 2.5 m
# box room with a pillar, a desk and a low cabinet; a short run for tests and quick checks.
name: test_room
description: "7 x 5 x 2.5 m room with a pillar, a desk and a cabinet (test scene)"
mesh:
  obj: meshes/test_room.obj
box:
  min: [-3.5, -2.5, 0.0]
  max: [3.5, 2.5, 2.5]
start: {x: -1.5, y: -0.5, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo
time_budget: 60
