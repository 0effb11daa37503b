# Robustness of the clearance-fit result away from any chosen operating point (docs/robustness.md):
# every draw is a new fixture error (tilt magnitude and azimuth, lateral offset) drawn by the
# scenario from run.seed, a new clearance, friction and insertion speed; each runs linear and
# screw at r/h 1 and 2.
# Run with:  python benchmarks/robustness.py          (200 draws, 600 runs)
#   or:      screwbench sweep scenarios/robustness.yaml
scenario: table5.yaml
samples: 200
seed: 0
set:
  - misalignment.hole_tilt_deg=0
  - misalignment.draw_tilt_deg=[0.1, 0.5]      # magnitude U(0.1, 0.5) deg, azimuth U(0, 360)
  - misalignment.draw_offset_mm=[0, 0.3]       # magnitude U(0, 0.3) mm, direction U(0, 360)
  - misalignment.random_tilt_deg=0
  - misalignment.random_offset_mm=0
  - misalignment.draw_peg_offset_mm=null       # the peg centred in the gripper (as measured)
strategies:
  linear: [controller.strategy=linear]
  screw_1: [controller.strategy=screw, controller.r_over_h=1]
  screw_2: [controller.strategy=screw, controller.r_over_h=2]
random:
  cell.hole_diameter_mm: {uniform: [29.97, 30.06]}   # peg 29.96 mm: clearance 0.01-0.1 mm
  cell.friction: {uniform: [0.05, 0.3]}
  controller.insertion_speed_mm_s: {uniform: [0.5, 2.0]}
levels:
  key: cell.hole_diameter_mm
  edges: [29.97, 29.985, 30.0, 30.03, 30.06]
