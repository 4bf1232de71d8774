"""Cost per point of the closed-form brush model (``treadsim.closed_form``), for scale."""

from __future__ import annotations

import numpy as np

from .problem import FZ, KB, MU, A
from .stats import time_repeats

FUNCTIONS = ("lateral_force", "aligning_moment", "pneumatic_trail", "stationary_fraction",
             "longitudinal_force", "combined_forces")


def measure(points: int = 1_000_000, repeats: int = 5) -> dict:
    """Median time per point [s] of each function on ``points`` slip values."""
    from treadsim import closed_form as cf

    alpha = np.radians(np.linspace(-60.0, 60.0, points))
    kappa = np.linspace(-0.5, 1.0, points)
    sigma = np.tan(alpha)
    args = {
        "lateral_force": (alpha, KB, A, MU, FZ),
        "aligning_moment": (sigma, KB, A, MU, FZ),
        "pneumatic_trail": (sigma, KB, A, MU, FZ),
        "stationary_fraction": (sigma, KB, A, MU, FZ),
        "longitudinal_force": (kappa, KB, A, MU, FZ),
        "combined_forces": (alpha, kappa, KB, A, MU, FZ),
    }
    result = {"points": points}
    for name in FUNCTIONS:
        fn = getattr(cf, name)
        fn(*args[name])
        t = time_repeats(lambda fn=fn, a=args[name]: fn(*a), repeats)
        result[name] = {"s_per_point": t.median / points, "ns_per_point": 1e9 * t.median / points,
                        "repeats": t.repeats, "spread": t.spread}
    return result
