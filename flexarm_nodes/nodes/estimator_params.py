"""Parameters describing the estimator's modal model, declared by both the estimator and
vibration_damping (lqr_hybrid must design on the same model the estimator runs)."""
from __future__ import annotations

from flexarm_nodes.estimation.estimator import BASELINES, TORQUE_INPUTS, EstimatorSettings
from flexarm_nodes.estimation.modal import JOINT_TREATMENTS
from flexarm_nodes.nodes.params import ParamSpec


def model_params() -> tuple[ParamSpec, ...]:
    return (
        ParamSpec('sensor_period', 0.002, 'sample period of the model (the plant\'s sensor '
                  'period)', 's', 1e-5, 1.0, read_only=True),
        ParamSpec('joints', 'free', "joint treatment: 'free' (torque-driven hub, seed 001) "
                  "or 'clamped' (velocity-controlled joints, accelerations as input)",
                  choices=JOINT_TREATMENTS, read_only=True),
        ParamSpec('n_modes', 0, 'flexible modes kept (0 = all of the robot model)', '', 0,
                  100, read_only=True),
        ParamSpec('use_strain', True, 'measure the strain gauges', read_only=True),
        ParamSpec('use_accel', True, 'measure the tip accelerometer', read_only=True),
        ParamSpec('torque_input', 'known', "joint torque from joint_states.effort is a known "
                  "input ('known') or the disturbance to estimate ('unknown')",
                  choices=TORQUE_INPUTS, read_only=True),
        ParamSpec('input_delay_steps', 0, 'h: samples between a pzt_voltage message and its '
                  'action in the plant', 'samples', 0, 100, read_only=True),
    )


def filter_params() -> tuple[ParamSpec, ...]:
    return (
        ParamSpec('process_std', 1e-6, 'process noise std per step on each modal state', '',
                  1e-15, 1e3, read_only=True),
        ParamSpec('disturbance_rate_std', 0.05, 'random-walk intensity of the disturbance '
                  'torque', 'N·m/√s', 1e-12, 1e6, read_only=True),
        ParamSpec('strain_noise_std', 0.1, 'strain measurement noise std', 'µε', 1e-9, 1e6,
                  read_only=True),
        ParamSpec('accel_noise_std', 0.05, 'accelerometer noise std', 'm/s²', 1e-9, 1e6,
                  read_only=True),
        ParamSpec('baseline', 'first_sample', 'measurement baseline removed before '
                  'filtering', choices=BASELINES, read_only=True),
    )


def settings_from(p: dict) -> EstimatorSettings:
    return EstimatorSettings(
        dt=p['sensor_period'], joints=p['joints'], n_modes=p['n_modes'],
        use_strain=p['use_strain'], use_accel=p['use_accel'], torque_input=p['torque_input'],
        input_delay_steps=p['input_delay_steps'],
        process_std=p.get('process_std', 1e-6),
        disturbance_rate_std=p.get('disturbance_rate_std', 0.05),
        strain_noise_std=p.get('strain_noise_std', 0.1),
        accel_noise_std=p.get('accel_noise_std', 0.05), baseline=p.get('baseline',
                                                                       'first_sample'))
