seed: 7
time_budget_s: 120
planner: splat
controller: geometric
deterministic: true
modelled_planning_time_s: 0.5
deterministic_rrt_iterations: 2000
dynamics_rate_hz: 1000
odometry_rate_hz: 100
depth_rate_hz: 20
edf_period_s: 0.5
volume_period_s: 0.1
depth_noise: true
odometry_noise: false
control_on_odometry: false
planning_margin_voxels: 1.5
tracking_margin_m: 0.03
edf_clip_m: 2.0
planner_time_budget_s: 1.0
render_threads: 2
max_failed_iterations: 20
reconstruction: true
reconstruction_rate_hz: 5
recall_period_s: 10
planner_params: {reachable_goals: false, rrt_reach_m: 10, threads: 2}
camera_mount_m: [0.1, 0.0, 0.03]
camera_tilt_rad: 0.2
