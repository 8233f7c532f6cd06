layout: tum
camera: {preset: tum_fr1, d_max: 4.5, distortion: [11. ,-0.01, 0, 1, 0]}
depth_scale: 5000
invalid_raw: [0]
frame_step: 2
max_frames: 100
association: {max_dt_s: 0.02, max_gap_s: 0.1}
map: {resolution_m: 0.05, box_min: [-3, -3, -1], box_max: [3, 3, 3]}
reconstruction: {voxel_m: 0.02, truncation_m: 0.06}
