# The Table 5 setup on a UR5 (example-robot-data URDF through the same cell builder).
# Sweep it over r/h with:  screwbench sweep scenarios/table5.yaml --param controller.r_over_h=0,0.6,1,1.5,2
name: ur5_clearance
robot: ur5
cell:
  peg_diameter_mm: 29.96       # aluminium peg
  hole_diameter_mm: 30.00      # aluminium hole: 0.04 mm diametral clearance
  hole_depth_mm: 60
  hole_chamfer_mm: 1.0
  friction: 0.15               # aluminium on aluminium
misalignment:
  # The physical cause of sustained contact: the hole axis is tilted 0.175 deg from where the
  # robot believes it is, so the peg keeps two-point contact while the rotational admittance
  # turns it into line (docs/controller.md, "operating point").
  hole_tilt_deg: 0.175
  hole_tilt_azimuth_deg: 0
controller:
  strategy: linear
  r_over_h: 1.0
  insertion_speed_mm_s: 1.0
  motion_step_mm: 1.0          # depth per half cycle: theta_screw = +-1 mm / (2 h), f_screw = v_a / 2 mm
  stiffness: [0.006, 0.006, 0.01, 0.003, 0.003, 0.003]   # paper's K_e, mm/N and deg/(N m) per step
  reference_wrench: [0, 0, -50, 0, 0, 0]
  control_period_ms: 12          # controller period; set-points are filtered over it
  admittance_step_mm: 0.5       # K_e per 0.5 mm of insertion: T_s = 0.5 mm / v_a (500 ms at 1 mm/s)
run:
  depth_mm: 30                 # from the bottom of the chamfer
  window_mm: [22, 28]
  timestep_ms: 0.5              # MuJoCo step (converged: benchmarks/convergence.py)
  seed: 0
