"""The motion planner: start configuration, joint rates, redundancy.

The initial configuration by inverse kinematics, then joint rates from end-effector
velocities with nonconserved momentum, with a posture objective in the null space of
redundant arms. It hands the joint rates to the integrator and the finished ``Plan`` to the
dynamics.
"""
