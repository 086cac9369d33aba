"""Output beyond files and plots: rerun recordings of sweeps, simulations and runs (rerun).

May import everything that produces results (the foundation, mj for the model's geometry).
"""
