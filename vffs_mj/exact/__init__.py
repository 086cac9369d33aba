"""The exact periodic orbits of eq. (9)-(10): the piecewise-linear flow in closed form, the period map
and its monodromy (periodic), the orbits' operating quantities (operating), and the continuation
in frequency or a parameter with stability and bifurcations (continuation).

May import the top-level foundation (errors, params, physics, peaks, files, plotting, results);
nothing of marching, mj, machine, sizing, calibration, output or cli.
"""
