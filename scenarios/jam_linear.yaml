# A hole tilted 2 deg from where the robot believes it is: the peg wedges in two-point contact
# just below the chamfer and linear insertion jams (reported as "jammed", with the depth).
name: jam_linear
robot: irb1200_5_09
misalignment:
  hole_tilt_deg: 2.0
controller:
  strategy: linear
  insertion_speed_mm_s: 1.0
  admittance_step_mm: 0.5       # K_e per 0.5 mm of insertion: T_s = 0.5 mm / v_a (500 ms at 1 mm/s)
run:
  depth_mm: 30
  window_mm: [22, 28]
  jam_time_s: 2.0
