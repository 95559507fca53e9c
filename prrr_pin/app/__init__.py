"""The application on top of the step and the configuration: the ``prrr-pin`` commands, the
run's files and metrics, figures, the browser replay and its server, sweeps on Dask, robot
inspection, and the experiments that ship with the package."""
