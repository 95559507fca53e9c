"""prrr_pin: energy-optimal inverse kinematics of redundant arms on Pinocchio and proxsuite.

Data flows one way: config -> model, trajectory, method, velocity box -> step loop -> results,
plots. See README.md.
"""
