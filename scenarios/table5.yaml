# The paper's Section V.C clearance-fit experiment (Table 5), linear insertion.
# Sweep it over r/h with:  screwbench sweep scenarios/table5.yaml --param controller.r_over_h=0,0.6,1,1.5,2
# and the paper's 10 repeats with --repeats 10: each repeat (run.seed) draws its fixture error
# (below), its sensor noise and the sensor's per-run bias and drift.
name: table5
robot: irb1200_5_09
cell:
  peg_diameter_mm: 29.96       # aluminium peg
  hole_diameter_mm: 30.00      # aluminium hole: 0.04 mm diametral clearance
  hole_depth_mm: 60
  hole_chamfer_mm: 1.0
  friction: 0.15               # aluminium on aluminium
misalignment:
  # The physical cause of sustained contact is a fixture error the robot does not know. The
  # paper gives none and re-clamped between its 10 repeats, so each repeat (run.seed) draws one
  # (docs/cell_parameters.md, docs/experiments.md):
  draw_tilt_deg: [0.1, 0.3]        # hole tilt, azimuth uniform 0-360 deg: below 0.1 deg no contact
                                   # before the 22-28 mm window, above 0.3 the entry wedge jams
  draw_offset_mm: [0, 0.05]        # hole offset: a taught hole (+-0.025 mm repeatability + fixture)
  draw_peg_offset_mm: [0, 0.03]    # the peg off-centre in the gripper: the axis offset d (Eq. 26)
sensor:
  force_noise_n: 0.05          # white noise on each force axis, seeded by run.seed
  torque_noise_nm: 0.002
controller:
  strategy: linear
  r_over_h: 1.0
  insertion_speed_mm_s: 1.0
  motion_step_mm: 1.0          # depth per half cycle: theta_screw = +-1 mm / (2 h), f_screw = v_a / 2 mm
  stiffness: [0.006, 0.006, 0.01, 0.003, 0.003, 0.003]   # paper's K_e, mm/N and deg/(N m) per step
  reference_wrench: [0, 0, -50, 0, 0, 0]
  control_period_ms: 12          # controller period; set-points are filtered over it
  # K_e per admittance step T_s = admittance_step_mm / v_a. CALIBRATED (one of the two declared
  # calibrations, docs/experiments.md): the step at which the mean linear F_z over 22-28 mm of
  # 100 drawn repeats is Table 5's -11.12 N (0.5 mm gave -10.62 +- 0.21 N, 0.535 mm -11.47 +- 0.24,
  # 0.56 mm -12.07 +- 0.25; interpolated).
  admittance_step_mm: 0.52
run:
  depth_mm: 30                 # from the bottom of the chamfer
  window_mm: [22, 28]
  timestep_ms: 0.5              # MuJoCo step (converged: benchmarks/convergence.py)
  seed: 0
