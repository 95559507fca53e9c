"""The step: its problem and result, the parts that fill it (tasks and their trajectories,
objective terms, limits) and the methods that solve it, each the compiled core's class with
its options beside it, the kinematic state they read, the loop that runs the steps, what a run
records, and what a recorded run costs (the energy account) and traces (its paths). Nothing
here reads a config file or writes one."""
