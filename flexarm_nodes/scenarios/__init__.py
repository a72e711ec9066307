"""Scenario files (config/scenarios/*.yaml): which robot, which nodes with which parameters,
the start configuration, timed goals and disturbances, the run length (schema: docs/plantnode.md,
Scenario files)."""
