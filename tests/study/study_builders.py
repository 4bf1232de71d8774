"""Builders of small studies (imported by the tests of this folder): a tiny bristle scenario (8 x 2 bristles, 5 slip angles) and
study files over it."""

from __future__ import annotations

from treadsim.validation.builders import scenario_text, steady_test

BASE_SWEEP = '{ start = "0 deg", stop = "20 deg", num = 5 }'


def base_text(nx: int = 8, ny: int = 2, num: int = 5) -> str:
    """Compound A (k_b 7.6 N/mm^2, mu 1.2) on the flat road, bristle solver, one steady
    test "sweep" of ``num`` slip angles 0..20 deg at 3.7 km/h and 65 N."""
    sweep = f'{{ start = "0 deg", stop = "20 deg", num = {num} }}'
    return scenario_text(nx, steady_test(name="sweep", slip_angle=sweep), ny=ny,
                         name="study-base")


def study_text(body: str, *, design: str = "grid", extra: str = "") -> str:
    """A study file over ``base.toml`` beside it, with factor tables ``body``."""
    return (f'[study]\nname = "tiny"\nscenario = "base.toml"\ndesign = "{design}"\n'
            f"{extra}\n{body}")


KB_MU = ('[[factor]]\nkey = "tread.kb"\nvalues = ["6 N/mm^2", "7.6 N/mm^2"]\n\n'
         '[[factor]]\nkey = "friction.mu"\nvalues = [0.8, 1.0, 1.2, 1.4]\n')
"""A 2 x 4 grid: 8 runs."""


