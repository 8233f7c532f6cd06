# gazebo_models "powerplant" (CC BY 3.0, Nathan Koenig / Open Robotics; scenes/meshes/ATTRIBUTION.md),
# placed as in RotorS' powerplant world and cropped to the AEP-style exploration box: the
# POWERPLANT scene. Outdoor: the caps (ground at 0.01, sky at 26) and the box bound flight, not
# sight, so the scene is open (sealed: false).
name: powerplant_gazebo
description: "Gazebo powerplant model (real mesh), cropped to the AEP exploration box: open outdoor structure, POWERPLANT"
mesh:
  obj: meshes/powerplant_aep_box.obj
box:
  min: [-40.0, 9.0, 0.0]
  max: [-7.0, 34.51, 26.0]
caps: {floor: 0.01, ceiling: 26.0}
start: {x: -23.0, y: 20.0, z: 5.0, yaw: 0.0}
resolution: 0.2
camera: flybo
limits: {v_max: 1.5, a_max: 2.5, yaw_rate: 1.5707963267948966}
time_budget: 1860
sealed: false
