seed: 3
planner_params:
  global_paths: true
