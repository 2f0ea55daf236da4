"""The robot model: descriptions in, a free-floating Pinocchio robot out.

A URDF or xacro file (or arms mounted on a box satellite, written as one URDF) is
reviewed, then loaded as a Pinocchio model whose root joint is the satellite's free-flyer;
planar robots and the scenario template of any robot live here too. It hands a ``Robot``
(frames, joint limits, masses) to the tasks, the planner and the dynamics.
"""
