# Jam-rate study with a third variant: the screw turning by the programmed v_a T (it keeps
# turning while stalled) beside linear and Eq. 42 on the actual dz (docs/jamming.md); the same
# draws as jam_rate.yaml. Run with:  screwbench sweep scenarios/jam_rate_programmed.yaml
# Each sample draws a hole tilt, its azimuth and a friction coefficient (seeded by seed and the
# sample index), and runs once per strategy with the same draw.
scenario: table5.yaml
samples: 100
seed: 0
strategies:
  linear: [controller.strategy=linear]
  screw: [controller.strategy=screw, controller.r_over_h=1]
  programmed: [controller.strategy=screw, controller.r_over_h=1, controller.screw_increment=programmed]
random:
  misalignment.hole_tilt_deg: {uniform: [0.1, 1.5]}
  misalignment.hole_tilt_azimuth_deg: {uniform: [0, 360]}
  cell.friction: {normal: [0.15, 0.02]}
levels:
  key: misalignment.hole_tilt_deg
  edges: [0.1, 0.3, 0.5, 0.7, 0.9, 1.1, 1.5]
