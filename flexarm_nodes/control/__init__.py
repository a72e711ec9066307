"""Inner-cascade control cores (ROS-free; every step takes t and/or dt).

pi: PI joint velocity loop with anti-windup and torque limit ([EAMPC] §2).
limits / watchdog / trajectory / velocity_loop: reference shaping, stale-input watchdogs and
the trajectory executor of velocity_controller.
filters, strain_feedback, pzt_velocity, lqr, lqr_hybrid, damping: the vibration-damping laws
(docs/architecture.md, Algorithms; [OptPZT], [DelayKF], [EAMPC]).
closed_loop: an in-process plant + cascade runner for tuning, figures and tests.
"""
