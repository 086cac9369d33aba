"""The screen in its vertical plane: both frames translate along and normal to the deck and pitch.

``model`` (the six coordinates' mechanics and the panels' stretch rows), ``exact`` (exact periodic
orbits, stability and continuation), ``measures`` (what a designer reads at the feed end, the
centre and the discharge end), ``modes`` (natural frequencies and mode shapes), ``linearization``
(one equivalent stiffness per panel), ``newmark`` (an n-DOF Newmark-beta), ``mujoco`` (the MJCF
model of ``mjcf/planar/`` and its steady states), ``sweep`` (every method over a frequency grid,
the files and plots). May import the top-level foundation, ``exact``, ``marching`` and ``mj``.
"""
