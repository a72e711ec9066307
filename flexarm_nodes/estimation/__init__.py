"""State and disturbance estimation for the inner cascade (ROS-free core).

modal: discrete modal model of the elastic links from a LinearModel ([DelayKF] §2.3–2.4).
delay_free: the delay-free transform of an h-sample input delay ([DelayKF] §2.4).
kalman: random-walk disturbance augmentation and the Kalman filter ([DelayKF] §3), NIS.
"""
