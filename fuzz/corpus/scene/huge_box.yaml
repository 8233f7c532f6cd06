# A 900 x 900 x 30 m box at 0.2 m: 3.04e9 voxels, within the map's per-axis and total limits
# but far beyond the memory of a run on one machine. voxplore-sim must refuse it before it
# allocates anything, naming the voxel count, the bytes needed and the limit.
name: huge_box
description: "a hangar-sized box around one pillar, too large to map at 0.2 m"
mesh:
  obj: pillar.obj
box:
  min: [-450.0, -450.0, 0.0]
  max: [450.0, 450.0, 30.0]
caps: {floor: 0.0, ceiling: 30.0}
start: {x: 5.0, y: 0.0, z: 1.5, yaw: 0.0}
resolution: 0.2
camera: flybo
