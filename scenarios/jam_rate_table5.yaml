# Jam-rate study at Table 5's own gains (k_theta = 0.003 deg/(N m) per admittance step), where the
# rotational admittance turns the peg into line at only 0.006 deg/s per N m: jams are decided
# by that race, not by friction, and the screw cannot do better than linear (docs/jamming.md).
# Run with:  screwbench sweep scenarios/jam_rate_table5.yaml
# 100 draws over 0.1-1.5 deg, three variants: linear,
# the driven screw (Eq. 42 on the programmed v_a T) and Eq. 42 on the actual dz.
scenario: table5.yaml
samples: 100
seed: 0
strategies:
  linear: [controller.strategy=linear]
  screw: [controller.strategy=screw, controller.r_over_h=1]  # Eq. 42 on the programmed v_a T (default)
  eq42_actual: [controller.strategy=screw, controller.r_over_h=1, controller.screw_increment=actual]
random:
  misalignment.hole_tilt_deg: {uniform: [0.1, 1.5]}
  misalignment.hole_tilt_azimuth_deg: {uniform: [0, 360]}
  cell.friction: {normal: [0.15, 0.02]}
levels:
  key: misalignment.hole_tilt_deg
  edges: [0.1, 0.3, 0.5, 0.7, 0.9, 1.1, 1.5]
