# A small two-storey building for the test suite (tests/test_exploration_run.cpp): on each
# storey a corridor with two rooms off it behind 1.1 m doors, a stairwell with a flight of
# stairs joining the storeys, and on the ground floor a closet behind a 0.5 m slit that the
# vehicle (0.6 m across) cannot pass. Every room the vehicle can enter must be entered.
name: two_storey
description: "9 x 6 x 5.2 m two-storey building: corridors, four rooms behind 1.1 m doors, a stairwell, a closed-off closet (test scene)"
mesh:
  obj: meshes/two_storey.obj
box:
  min: [-4.5, -3.0, 0.0]
  max: [4.5, 3.0, 5.2]
start: {x: -3.5, y: -2.3, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo
time_budget: 600
