"""The physics of the free-floating system: momentum and dynamics.

The system momentum and momentum matrix about the world origin, the inverse dynamics
along a plan (joint torques, base residual) and the forward-dynamics replay. It hands the
momentum to the planner and the torques and the replayed motion to the run's results.
"""
