"""The motion asked for and the loads acting: trajectories, tasks, loads, profiles.

End-effector reference trajectories, the tasks that bind a frame to a trajectory along
chosen axes, and the external forces and moments with their time profiles. It hands the
references (position, velocity, acceleration) to the planner and the load wrenches to the
momentum, the planner and the dynamics.
"""
