"""Blocks written in Python: three of the thesis' blocks re-implemented on the bindings,
as templates for your own force law or resolver (the `mm.blocks.UserForceLaw` /
`mm.blocks.UserResolver` protocols) and as the subject of the per-step cost benchmark
(`crates/mm-py/benches/python_blocks.py`).

Each reproduces its Rust block's closed-loop run to 1e-12 (`crates/mm-py/tests/test_blocks.py`)::

    import mm
    from mm.python_blocks import PiDecay, PlanarAnalytic
    res = mm.run(sc, force_law=PiDecay(0.0, 0.01, 0.01),
                 resolver=PlanarAnalytic(mm.PlanarModel(rho_min=1.0, delta=1.5)))

Units and frames as in the scenario files: forces in N (world frame W), positions in m,
times in s.
"""

import numpy as np

import mm

__all__ = ["PiDecay", "PiDecayNumPy", "PlanarAnalytic"]


class PiDecay:
    """The PI force law with integral decay, Eq. 4.10/4.12 in leaky form, as
    `mm_force::PiDecay` without a limit: per axis, with the force error e = f_d − f (N),
    I ← I − k_d I + e dt and the offset p_f = k_p e + k_i I (m).

    ``k_p`` (m/N), ``k_i`` (m/(N·s)) and ``k_d`` (decay per control step, 0 ≤ k_d ≤ 1)."""

    def __init__(self, k_p, k_i, k_d):
        self.k_p, self.k_i, self.k_d = k_p, k_i, k_d
        self.integral = [0.0, 0.0, 0.0]

    def reset(self):
        self.integral = [0.0, 0.0, 0.0]

    def update(self, dt, f_desired, f_measured):
        p = [0.0, 0.0, 0.0]
        for i in range(3):
            df = f_desired[i] - f_measured[i]
            decayed = self.integral[i] - self.k_d * self.integral[i]
            self.integral[i] = decayed + df * dt
            p[i] = self.k_p * df + self.k_i * self.integral[i]
        return p


class PiDecayNumPy(PiDecay):
    """The same law in NumPy vector operations (elementwise: the same numbers)."""

    def reset(self):
        self.integral = np.zeros(3)

    def update(self, dt, f_desired, f_measured):
        df = f_desired - f_measured
        self.integral = (self.integral - self.k_d * self.integral) + df * dt
        return self.k_p * df + self.k_i * self.integral


class PlanarAnalytic:
    """The thesis' planar resolver (Eq. 4.7, errata; minimal base motion from the last
    planned base) on the ρ map of the bindings, as `mm_redundancy::PlanarAnalyticResolver`."""

    def __init__(self, model):
        self.m, self.d, self.last = model, model.offset[0], None

    def reset(self):
        self.last = None

    def resolve(self, t, dt, reference, measurement):
        p, v, a = reference.p, reference.v, reference.a
        x, y = p[0], p[1]
        jets = self.m.manipulability_band_jet(y)
        band = (jets[0][0], jets[1][0])
        xb_bar = measurement.base_pose[0] if self.last is None else self.last
        free = x - self.d - xb_bar
        if free < band[0] or free > band[1]:
            b, d1, d2 = jets[1 if free > band[1] else 0]
            rho, rho_d, rho_dd = b, d1 * v[1], d2 * v[1] * v[1] + d1 * a[1]
        else:
            rho, rho_d, rho_dd = free, v[0], a[0]
        arm = self.m.arm_target((x, y), rho)
        x_b = self.m.base_of_rho(x, rho)
        self.last = x_b
        return mm.Split(
            arm_p=(arm[0], arm[1], 0.0),
            arm_v=(rho_d, v[1], 0.0),
            arm_a=(rho_dd, a[1], 0.0),
            base_p=(x_b, 0.0, 0.0),
            base_v=(v[0] - rho_d, 0.0, 0.0),
            base_a=(a[0] - rho_dd, 0.0, 0.0),
            rho=(rho, 0.0, 0.0),
            rho_limits=self.m.rho_bounds(y),
            rho_band=band,
        )
