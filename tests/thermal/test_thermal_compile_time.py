"""The first ``[thermal]`` run compiles the thermal kernels with the others, before the
first test: counted as compile time, not as the run's (a new-user trial's first thermal
run printed ``run 25.4 s, compile 54.2 s``, 24.7 s of the run being the thermal kernels'
compile; the next run took 0.49 s)."""

from pathlib import Path

import treadsim
from treadsim.solvers.bristle import binding

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def test_warm_up_has_the_thermal_kernels_compiled_with_the_rigid_ones(monkeypatch):
    asked: list[tuple[str, ...]] = []

    def ensure_compiled(kinds):
        asked.append(tuple(kinds))
        return 2.5                       # seconds the child "took"

    monkeypatch.setattr(binding, "_compiled", {})
    monkeypatch.setattr(binding.tk, "ensure_compiled", ensure_compiled)
    thermal = treadsim.load_scenario(SCENARIOS / "lat100_compound_A_thermal.toml")
    spent = binding.warm_up(scenario=thermal)
    assert asked == [(f"rigid-{binding.rigid_loop(thermal)}", "thermal")]
    assert spent >= 2.5 and binding._compiled["thermal"] == 2.5
    binding.thermal_compiled()           # at the first thermal kernel call: nothing more
    assert len(asked) == 1
    # a scenario without [thermal] does not compile them
    monkeypatch.setattr(binding, "_compiled", {})
    plain = treadsim.load_scenario(SCENARIOS / "lat100_compound_A.toml")
    binding.warm_up(scenario=plain)
    assert asked[-1] == ("rigid-coulomb",) and "thermal" not in binding._compiled
    # ... unless its friction depends on pressure (the thermal kernel runs then too)
    monkeypatch.setattr(binding, "_compiled", {})
    text = (SCENARIOS / "lat100_compound_A.toml").read_text(encoding="utf-8")
    pressed = treadsim.loads_scenario(text.replace(
        "mu = 1.2 ", 'mu = 1.2\npressure_exponent = 0.1\nreference_pressure = "0.5 MPa" ', 1))
    binding.warm_up(scenario=pressed)
    assert asked[-1][-1] == "thermal"
