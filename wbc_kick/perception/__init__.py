"""Where the ball is.

The simulated cameras, ball detection, the Kalman filter, head control, the camera observer and
the ground-truth observer.
"""
