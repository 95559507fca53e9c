# The drift-corrected QP on the paper's circle with the URDF's bounds: how much energy each
# potential weight wp and task weight wt buy, and what they cost in tracking.
base: ../drift_corrected.yaml
grid:
  objective.1.wp: [0.0, 0.25, 0.5, 1.0]
  ik.wt: [30.0, 100.0, 300.0, 1000.0, 3000.0]
