# Jam-rate study (issue: jamming analysis): linear vs screw over randomised hole tilt, azimuth,
# position and friction. Run with:
#   screwbench sweep scenarios/jam_rate.yaml [--workers N | --dask-local N]
# Each sample draws a hole tilt, its azimuth, a hole offset and a friction coefficient (seeded
# by seed and the sample index), and runs once per strategy with the same draw.
#
# Two choices make this a test of the paper's Section III claim (docs/jamming.md):
# - The rotational admittance turns the peg into line 10x faster than Table 5's (k_theta 0.03
#   deg/(N m) per admittance step; loop gain 0.24 < 1), so that whether a tilted peg jams is decided
#   by friction at the two-point contact, not by how fast the controller can turn it
#   (jam_rate_table5.yaml shows that other regime: there linear and screw tie).
# - "screw" is driven: Eq. 42 turns by the programmed v_a T, so the arm keeps turning the peg
#   when its insertion stalls (the paper's "large enough applied moment M_z"; the SPEC's reading,
#   the default). "eq42_actual" turns by the achieved dz: it stops turning with the peg.
scenario: table5.yaml
samples: 150
seed: 0
# With the physical inertia at a uniform 0.5 ms step and no error control, 44 of these 450 runs
# let the peg deeper into a wall than the clearance while it crosses the chamfer (offsets up to
# 0.45 mm); the step's error control (run.error_control, the default) refines those periods.
# A run whose contact still went deeper than the 3.5 um validity limit is reported not valid and left out of the
# success rates (`sim.validity`).
set: ["controller.stiffness=[0.006,0.006,0.01,0.03,0.03,0.003]"]
strategies:
  linear: [controller.strategy=linear]
  screw: [controller.strategy=screw, controller.r_over_h=1]  # Eq. 42 on the programmed v_a T (default)
  eq42_actual: [controller.strategy=screw, controller.r_over_h=1, controller.screw_increment=actual]
random:
  misalignment.hole_tilt_deg: {uniform: [0.2, 2.6]}
  misalignment.hole_tilt_azimuth_deg: {uniform: [0, 360]}
  cell.friction: {normal: [0.15, 0.02]}
  # the hole's position error (mm, each axis), taken up by the 1 mm chamfer
  misalignment.hole_offset_mm: [{normal: [0, 0.15]}, {normal: [0, 0.15]}]
levels:
  key: misalignment.hole_tilt_deg
  edges: [0.2, 0.6, 1.0, 1.4, 1.8, 2.2, 2.6]
