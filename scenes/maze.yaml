# FLYBO MAZE stand-in (thesis Table 3.1; box and start from DESIGN §8), generated
# deterministically by sim/scene_generators.cpp from the seed below.
name: maze
description: "20.2 x 20.2 x 2.5 m maze of flat vertical walls, several branches and loops, no objects"
mesh:
  generator: maze
  seed: 1
  parameters:
    cells: 9
    loops: 6
box:
  min: [-10.1, -10.1, 0.0]
  max: [10.1, 10.1, 2.5]
start: {x: 0.0, y: 0.0, z: 1.2, yaw: 0.0}
resolution: 0.1
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
# The benchmark's settings of planners on this scene (docs/decisions.md, "Planner settings per
# scene"): AEP's gain thresholds scaled to what a 2 m x 2.5 m corridor can show, NBVP's gain
# range the camera's.
planner_params:
  aep: {gain_zero: 5, frontier_gain: 3}
  nbvp: {gain_range_m: 5}
