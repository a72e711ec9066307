"""Report plot axes: a value axis spans at least its floor; time from the run's first sample."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.cli.bag_series import RunData, to_stamp_time
from flexarm_nodes.cli.report_plots import AXIS_FLOORS, apply_floor, run_start
from flexarm_nodes.metrics.series import Series


def test_flat_signal_axis_is_widened_to_the_floor():
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1, 2], [0.0, 1e-18, 0.0])
    apply_floor(ax, AXIS_FLOORS['joint_angles'])
    lo, hi = ax.get_ylim()
    assert hi - lo == pytest.approx(AXIS_FLOORS['joint_angles'])
    ax.plot([0, 1], [-3.0, 3.0])
    ax.relim()
    ax.autoscale()
    apply_floor(ax, AXIS_FLOORS['joint_angles'])
    assert ax.get_ylim()[1] - ax.get_ylim()[0] > 6.0  # a real signal keeps its autoscale
    plt.close(fig)


def test_run_start_is_the_earliest_stream():
    run = RunData(joints=Series(np.array([2.0, 3.0]), np.zeros((2, 1)), ('a.position',)),
                  strain=Series(np.array([1.5, 3.0]), np.zeros((2, 1)), ('g',)))
    assert run_start(run) == 1.5


def test_log_times_map_onto_stamp_time():
    log = [10.0, 15.0, 20.0]   # receive times, 5x stretched
    stamp = [0.0, 1.0, 2.0]
    assert to_stamp_time([12.5, 20.0, 21.0, 9.0], log, stamp).tolist() == \
        pytest.approx([0.5, 2.0, 3.0, -1.0])
