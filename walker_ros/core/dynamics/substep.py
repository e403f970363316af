"""The integrator's largest sub-step, in a module without compiled code: the parameter tables
that default to it (``swing_params``) are read by nodes that run no integrator (the recorder, the
slope estimator), and importing numba costs such a process ~0.4 s and ~60 MB."""

#: Largest sub-step in dimensionless time. With the classical RK4 this gives about 1e-12 global
#: error over one step of the walker (test/core/dynamics/test_integrator.py, against DOP853
#: at 1e-13).
DEFAULT_MAX_SUBSTEP = 1.0 / 256.0
