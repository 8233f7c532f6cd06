# A million simulated seconds, the explored volume logged every millisecond and the pose at
# 10 kHz: 10^9 volume samples and 10^10 poses, far beyond any machine.
time_budget_s: 1000000
volume_period_s: 0.001
dynamics_rate_hz: 10000
odometry_rate_hz: 10000
