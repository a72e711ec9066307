"""Offline motion (ROS-free): moves planned before they start, so the arm arrives without
ringing (docs/offline.md).

- :mod:`.shapers`: :class:`Shaper` (impulse train), ZV / ZVD / EI / 2-hump EI from a
  frequency and damping ratio, :func:`~.shapers.convolve` for several modes,
  :func:`~.shapers.residual` (percent residual vibration) and :func:`~.shapers.apply` (a
  shaped joint trajectory)
- :mod:`.shaper_modes`: the modes to shape for: a plant's linearisation at the start and goal
  poses, or a ``flexarm identify`` YAML; :func:`~.shaper_modes.shaper_for_modes`,
  :func:`~.shaper_modes.shaper_for_move` (linearisation),
  :func:`~.shaper_modes.shaper_for_identified_move` (identify YAML)
- :mod:`.shaper_calibration`: residual vibration over a band of frequency error per shaper,
  and the recommendation rule of ``flexarm calibrate-shaper``
- :mod:`.knot_move`: the quintic point-to-point move with smooth deviations at n knots
  ([OptPZT]); :mod:`.batch_sim`: the closed loop on piezo_link for a whole population at once;
  :mod:`.ga_move`: the fitness (vibration energy during the move and residual) and its
  constraints; :mod:`.optimisers`: the GA (DEAP operators) and L-BFGS-B on it
  (docs/offline_ga.md)
- :mod:`.prescribed_hub`: the link under a hub that follows its plan exactly ([OptPZT] §4's
  simulation) and :func:`~.prescribed_hub.batch_for`; :mod:`.perturbed_plant`:
  :func:`~.perturbed_plant.perturbed_piezo_link`, a plant whose first frequency and damping
  differ from the model's (docs/offline_ga.md, Table 3)
"""
