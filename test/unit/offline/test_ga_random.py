"""The GA's private random stream: the same seed gives the same GA run while another thread
keeps drawing from the global `random` (as a Dask worker's event loop does), and the global
stream is neither used nor changed."""
from __future__ import annotations

import random
import threading

import numpy as np

from flexarm_nodes.offline.ga_random import private_random
from flexarm_nodes.offline.optimisers import GaSettings, run_ga


def sphere(X: np.ndarray) -> np.ndarray:
    return np.sum((X - 0.3) ** 2, axis=1)


def _ga() -> np.ndarray:
    return run_ga(sphere, -np.ones(4), np.ones(4), GaSettings(population=10, generations=8,
                                                              seed=4)).history_best


def test_another_thread_drawing_from_random_changes_nothing():
    alone = _ga()
    stop = threading.Event()
    draws = []

    def noise() -> None:
        while not stop.is_set():
            draws.append(random.random())
    t = threading.Thread(target=noise)
    t.start()
    try:
        runs = [_ga() for _ in range(3)]
    finally:
        stop.set()
        t.join()
    assert draws                                   # the other thread did draw meanwhile
    for r in runs:
        np.testing.assert_array_equal(r, alone)


def test_the_private_stream_is_random_seeded_alike_and_leaves_the_global_alone():
    from deap.tools import crossover, selection

    random.seed(11)
    expected_global = random.Random(11).random()
    with private_random(7) as rnd:
        ref = random.Random(7)
        assert crossover.random.random() == ref.random()
        assert rnd.random() == ref.random()      # the operators' stream is the one yielded
    assert random.random() == expected_global
    random.seed(3)
    assert selection.random.random() == random.Random(3).random()   # outside: the global
