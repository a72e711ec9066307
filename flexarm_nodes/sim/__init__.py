"""The ROS-free plant simulation core behind the plant_sim node (docs/architecture.md, Timing
and lockstep protocol).

Every function takes the time it needs (sim time t, wall time `now`, step dt) as an argument;
nothing here reads a clock. The node owns time and only converts messages and publishes.

- :mod:`.config`: SimConfig (rates, timeouts, safe behaviour) and the sample grid.
- :mod:`.commands`: zero-order-hold command inputs with validation and drop counting.
- :mod:`.safety`: the stale-command brake law.
- :mod:`.disturbances`: timed external wrench pulses.
- :mod:`.lockstep`: which inputs stamped t_k have arrived; resend/timeout decisions.
- :mod:`.pacing`: real-time pacing (catch up by steps), rate gates, real-time factor.
- :mod:`.loop`: SimLoop, one sensor period at a time.
- :mod:`.free_decay`: natural frequencies measured from free-decay runs.
- :mod:`.urdf`: a minimal URDF for robots that ship none.
"""
