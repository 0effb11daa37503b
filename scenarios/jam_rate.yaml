# Jam-rate study (issue: jamming analysis): linear vs screw over randomised misalignment and
# friction. Run with:  screwbench sweep scenarios/jam_rate.yaml [--workers N | --dask-local N]
# Each sample draws a hole tilt, its azimuth and a friction coefficient (seeded by seed and the
# sample index), and runs once per strategy with the same draw.
scenario: table5.yaml
samples: 100
seed: 0
strategies:
  linear: [controller.strategy=linear]
  screw: [controller.strategy=screw, controller.r_over_h=1]
random:
  misalignment.hole_tilt_deg: {uniform: [0.1, 1.5]}
  misalignment.hole_tilt_azimuth_deg: {uniform: [0, 360]}
  cell.friction: {normal: [0.15, 0.02]}
levels:
  key: misalignment.hole_tilt_deg
  edges: [0.1, 0.3, 0.5, 0.7, 0.9, 1.1, 1.5]
