"""Design at the operating point: the forms of a target, a range and a scatter that the Python API
and the command line share (forms), every parameter value that meets a target (targets), maps
over two parameters (maps, with the dask plumbing), Monte Carlo over the parameters' scatter
(robustness), and parameter curves (parameter_curves).

May import the foundation and exact; never mj, machine, calibration, output or cli.
"""
