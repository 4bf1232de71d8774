"""Make the synthetic example data set in ``examples/data/`` with treadsim's closed form.

    python examples/make_synthetic_data.py [OUTDIR]      # default: examples/data
    python examples/make_synthetic_data.py --bristle [OUTDIR]   # default: examples/data/bristle

(``--bristle``: the same curves made with the bristle solver, the LAT100 ones on the
disk kinematics; see ``examples/synthetic_bristle.py``.)

For four compounds (A and E from the seed paper's Table 2, B and C invented between
them) it writes, as CSV with units in the header plus a sidecar TOML each:

* ``lat100_<c>_alpha``: a LAT100 slip-angle sweep, 0..60 deg in 0.5 deg steps, at 65 N
  and 3.7 km/h (F_y and M_z);
* ``tire_<c>_alpha``: a passenger-tire slip-angle sweep, -15..15 deg in 0.25 deg steps,
  at 4 kN and 60 km/h (F_y and M_z);
* ``tire_<c>_kappa``: the same tire's slip-ratio sweep, -0.3..0.3 in steps of 0.005 (F_x).

Every curve is the closed-form brush model (:mod:`treadsim.closed_form`; parabolic
pressure, rigid carcass, constant mu) plus Gaussian noise of standard deviation 1 % of
mu F_z on the forces and 1 % of mu F_z a on the moments, from one
``numpy.random.default_rng(SEED)`` drawn in the order the files are written. Compound
E's LAT100 curve also carries a constant vertical offset of +1.5 N (the seed's
"pseudo-camber" shift, Sect. 4.2). The true parameters are written to each sidecar's
``[extra]`` table and listed in ``examples/data/README.md``. The output is byte for
byte the same on every run (fixed seed, fixed formatting).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from treadsim import closed_form as cf

SEED = 2020
NOISE = 0.01                        # standard deviation as a share of mu F_z (and mu F_z a)

# compound: LAT100 k_b [N/mm^2], a [mm], mu, offset [N]; tire k_b [N/mm^2], mu
COMPOUNDS: dict[str, dict[str, float]] = {
    "A": {"kb": 7.6, "a": 3.7, "mu": 1.20, "offset": 0.0, "tire_kb": 9.0, "tire_mu": 1.00},
    "B": {"kb": 6.3, "a": 3.5, "mu": 1.15, "offset": 0.0, "tire_kb": 8.5, "tire_mu": 0.97},
    "C": {"kb": 6.8, "a": 3.4, "mu": 1.25, "offset": 0.0, "tire_kb": 8.1, "tire_mu": 1.06},
    "E": {"kb": 4.5, "a": 3.1, "mu": 1.00, "offset": 1.5, "tire_kb": 7.6, "tire_mu": 0.88},
}
LAT100 = {"load": 65.0, "speed": "3.7 km/h", "alpha_deg": np.linspace(0.0, 60.0, 121)}
TIRE = {"load": 4000.0, "speed": "60 km/h", "a": 70.0,           # a in mm (2a = 140 mm)
        "alpha_deg": np.linspace(-15.0, 15.0, 121), "kappa": np.linspace(-0.3, 0.3, 121)}


def _write(out: Path, stem: str, header: str, columns: list[tuple[np.ndarray, str]],
           meta: dict[str, str | float], extra: dict[str, str | float]) -> list[Path]:
    csv_path, toml_path = out / f"{stem}.csv", out / f"{stem}.toml"
    lines = [f"# synthetic: treadsim closed-form brush model + seeded noise "
             f"(examples/make_synthetic_data.py); {header}",
             ", ".join(name for _, name in columns)]
    fmts = [_FORMATS[name.split(" ")[0]] for _, name in columns]
    for row in zip(*(col for col, _ in columns), strict=True):
        lines.append(", ".join(format(v, f) for v, f in zip(row, fmts, strict=True)))
    csv_path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    toml = [f"{k} = {_toml(v)}" for k, v in meta.items()]
    toml += ["", "[extra]  # the true parameters of this synthetic curve"]
    toml += [f"{k} = {_toml(v)}" for k, v in extra.items()]
    toml_path.write_text("\n".join(toml) + "\n", encoding="utf-8")
    return [csv_path, toml_path]


_FORMATS = {"slip_angle": ".2f", "slip_ratio": ".3f", "Fy": ".3f", "Fx": ".3f", "Mz": ".5f"}


def _toml(v: str | float) -> str:
    return f'"{v}"' if isinstance(v, str) else repr(v)


def make(out: Path) -> list[Path]:
    """Write the data set into ``out`` (created if needed); return the files written."""
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(SEED)
    written: list[Path] = []
    for name, c in COMPOUNDS.items():
        kb, a, mu, fz = c["kb"] * 1e6, c["a"] * 1e-3, c["mu"], LAT100["load"]
        alpha = np.radians(LAT100["alpha_deg"])
        fy = cf.lateral_force(alpha, kb, a, mu, fz) + c["offset"]
        mz = cf.aligning_moment(np.tan(alpha), kb, a, mu, fz)
        fy = fy + rng.normal(0.0, NOISE * mu * fz, alpha.size)
        mz = mz + rng.normal(0.0, NOISE * mu * fz * a, alpha.size)
        extra = {"kb": f"{c['kb']} N/mm^2", "half_length": f"{c['a']} mm", "mu": mu,
                 "offset": f"{c['offset']} N", "noise_force": f"{NOISE * mu * fz:.6g} N",
                 "noise_moment": f"{NOISE * mu * fz * a:.6g} N*m", "seed": SEED}
        written += _write(out, f"lat100_{name}_alpha", f"LAT100 compound {name}",
                          [(LAT100["alpha_deg"], "slip_angle [deg]"), (fy, "Fy [N]"),
                           (mz, "Mz [N*m]")],
                          {"compound": name, "load": f"{fz:g} N", "speed": LAT100["speed"],
                           "machine": "LAT100", "test": "alpha-sweep",
                           "notes": "synthetic (closed-form brush + 1 % noise)"}, extra)

        kb, a, mu, fz = c["tire_kb"] * 1e6, TIRE["a"] * 1e-3, c["tire_mu"], TIRE["load"]
        extra = {"kb": f"{c['tire_kb']} N/mm^2", "half_length": f"{TIRE['a']} mm", "mu": mu,
                 "offset": "0 N", "noise_force": f"{NOISE * mu * fz:.6g} N",
                 "noise_moment": f"{NOISE * mu * fz * a:.6g} N*m", "seed": SEED}
        alpha = np.radians(TIRE["alpha_deg"])
        fy = cf.lateral_force(alpha, kb, a, mu, fz) + rng.normal(0.0, NOISE * mu * fz,
                                                                 alpha.size)
        mz = cf.aligning_moment(np.tan(alpha), kb, a, mu, fz) + rng.normal(
            0.0, NOISE * mu * fz * a, alpha.size)
        meta = {"compound": name, "load": f"{fz:g} N", "speed": TIRE["speed"],
                "machine": "tire", "notes": "synthetic (closed-form brush + 1 % noise)"}
        written += _write(out, f"tire_{name}_alpha", f"tire compound {name}",
                          [(TIRE["alpha_deg"], "slip_angle [deg]"), (fy, "Fy [N]"),
                           (mz, "Mz [N*m]")], {**meta, "test": "alpha-sweep"}, extra)
        kappa = TIRE["kappa"]
        fx = cf.longitudinal_force(kappa, kb, a, mu, fz) + rng.normal(0.0, NOISE * mu * fz,
                                                                      kappa.size)
        extra = {k: v for k, v in extra.items() if k != "noise_moment"}
        written += _write(out, f"tire_{name}_kappa", f"tire compound {name}",
                          [(kappa, "slip_ratio [-]"), (fx, "Fx [N]")],
                          {**meta, "test": "kappa-sweep"}, extra)
    return written


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    bristle = "--bristle" in args
    args = [a for a in args if a != "--bristle"]
    if bristle:
        from synthetic_bristle import make_bristle
        out = Path(args[0]) if args else Path(__file__).resolve().parent / "data" / "bristle"
        written = make_bristle(out)
    else:
        out = Path(args[0]) if args else Path(__file__).resolve().parent / "data"
        written = make(out)
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
