"""Time integration on the configuration manifold (RKMK4).

The Lie-group pieces of Runge-Kutta-Munthe-Kaas, the error-controlled stepper with dense
output on any grid, and the row-wise kernels doing many small vectors or matrices at once.
It hands the configurations on the time grid back to the planner and to the replay.
"""
