# TurtleBot3 Waffle Pi (ROBOTIS). Body, wheels and sensor mounts are in srlcli/sim/assets/turtlebot3_waffle_pi.urdf.
name: waffle_pi
urdf: turtlebot3_waffle_pi.urdf
wheel_radius_m: 0.033
wheel_separation_m: 0.287
max_v_mps: 0.26
max_w_radps: 1.82
# kinematic: exact unicycle integration of (v, w) over the control period (the thesis's velocity controller
# makes dynamics unimportant, 6.2.3). wheels: velocity-controlled wheel joints, physics sub-steps, contacts.
drive: kinematic
physics_dt_s: 0.004166666666666667  # 1/240 s, pybullet's default
wheel_max_torque_nm: 1.5
collision_distance_m: 0.26          # any lidar reading below this is a collision (4.3)
lidar:                              # LDS-01, downsampled to 40 beams over 2*pi (4.3)
  num_beams: 40
  min_range_m: 0.12
  max_range_m: 3.5
  noise_std_m: 0.0
camera:                             # Raspberry Pi camera, downsampled to 32x24 RGB (4.3)
  width_px: 32
  height_px: 24
  hfov_deg: 62.2
  render_scale: 2
  near_m: 0.01
  far_m: 20.0
