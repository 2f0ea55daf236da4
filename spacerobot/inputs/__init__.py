"""The one input layer: scenario and study files, validated with pydantic.

Every table and key of the scenario and study files is described once as a pydantic
model (field types, registries of trajectory and profile types, error wording) and read
into a ``Scenario`` (robot, tasks, loads, time grid, momentum mode, initial state). It hands
scenarios to the runs, and the study tables to the studies' sweeps.
"""
