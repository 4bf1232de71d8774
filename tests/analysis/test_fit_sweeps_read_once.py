"""The fit reads the curves' slip sweeps once (issue 12 leftover): the trial scenarios
built from the sweeps read the first time are the same, value for value, as those read
from the whole text, and the fit gives the same values (to 1e-12 relative) as the old
path that parsed every trial's whole text."""

from pathlib import Path

import numpy as np
import pytest

from treadsim.analysis import fit_scenario, read_curve
from treadsim.analysis.fit import model as fit_model

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "lat100_compound_A.toml"
CURVE = ROOT / "examples" / "data" / "lat100_A_alpha.csv"


def whole_text_every_time(self, x):
    """The old path: every trial scenario read from its whole text."""
    return self.scenario_from_text(x)


def test_later_trials_equal_the_whole_text_reading():
    seen = []
    real = fit_model.Evaluator.scenario_at

    def spy(self, x):
        scenario = real(self, x)
        seen.append((scenario, self.scenario_from_text(x)))
        return scenario

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(fit_model.Evaluator, "scenario_at", spy)
        fit_scenario(SCENARIO, read_curve(CURVE), "alpha-sweep", ["tread.kb", "friction.mu"],
                     max_nfev=4)
    assert len(seen) > 2
    for fast, whole in seen:
        assert fast.model_dump(exclude={"source_text"}) == whole.model_dump(
            exclude={"source_text"})
    # the curve's 121 slip angles, in radians, as the CSV gives them in degrees
    slip = seen[-1][0].test[0].slip_angle
    assert np.array_equal(np.asarray(slip), np.asarray(read_curve(CURVE).slip))


def test_the_fitted_values_equal_the_old_path():
    args = (SCENARIO, read_curve(CURVE), "alpha-sweep", ["tread.kb", "friction.mu"])
    new = fit_scenario(*args)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(fit_model.Evaluator, "scenario_at", whole_text_every_time)
        old = fit_scenario(*args)
    assert new.nfev == old.nfev
    for a, b in zip(new.params, old.params, strict=True):
        assert a.si_value == pytest.approx(b.si_value, rel=1e-12, abs=0.0)
        assert a.stderr == pytest.approx(b.stderr, rel=1e-12, abs=0.0)
    assert new.residual_rms == pytest.approx(old.residual_rms, rel=1e-12, abs=0.0)
