"""The exact periodic orbits of eq. (9)-(10): the piecewise-linear flow in closed form, the period map
and its monodromy (periodic), the orbits' operating quantities (operating), the continuation in
frequency or a parameter with stability (continuation) on its pseudo-arclength corrector
(corrector), its bifurcations and grazing (events), the curves a sweep shows (curves), and the
operating chart: fold curves in two parameters, cusps and grazing (chart).

May import the top-level foundation (errors, params, physics, peaks, files, plotting, results);
nothing of marching, mj, machine, sizing, calibration, output or cli.
"""
