"""The terminal table."""

from __future__ import annotations

from .targets import CONTENDED, THERMAL_TARGET


def _steady_note(k: dict) -> str:
    """The steady case of an elastic entry (``benchmarks.elastic_bench``), or ''."""
    if "steady_over_rigid_cost" not in k:
        return ""
    return (f"; steady {k['steady_over_rigid_cost']:.2f}x, "
            f"{k['steady_carcass_iterations_per_step']:.2f} iterations per step")


def _m(x: float | None) -> str:
    return "-" if x is None else f"{x / 1e6:8.1f}"


def kernel_table(kernels: list[dict], targets: list[dict]) -> str:
    by_entry: dict[tuple, list[str]] = {}
    for t in targets:
        key = (t["kernel"], t["nx"], t["ny"], t["threads"])
        thr = f"{t['threshold'] / 1e6:.0f}M" if t["unit"] == "updates/s" else f"{t['threshold']}x"
        by_entry.setdefault(key, []).append(
            f"{t['target'].split('-', 1)[1]} {'met' if t['met'] else 'MISSED'} (>= {thr})")
    head = (f"{'kernel':18s} {'grid':>9s} {'thr':>3s} {'M upd/s':>8s} {'cpu-rate':>8s} "
            f"{'spread':>6s} "
            f"{'reps':>4s} {'rows':>4s} {'cpu':>4s} {'NumPy M/s':>9s} {'how':>7s} "
            f"{'Nb/NumPy':>8s} {'x1t':>5s} {'eff':>5s}  targets")
    lines = [head, "-" * len(head)]
    for k in kernels:
        npy = k.get("numpy") or {}
        ratio = k.get("numba_over_numpy")
        sp = k.get("speedup_vs_1_thread")
        eff = k.get("parallel_efficiency")
        key = (k["kernel"], k["nx"], k["ny"], k["threads"])
        lines.append(
            f"{k['kernel']:18s} {str(k['nx']) + 'x' + str(k['ny']):>9s} {k['threads']:3d} "
            f"{_m(k['updates_per_s'])} {_m(k.get('updates_per_thread_cpu_s')):>8s} "
            f"{k['spread']:6.2f} {k['repeats']:4d} "
            f"{k['rows_timed']:4d} {k['cpu_share']:4.2f}"
            f"{'!' if k['cpu_share'] < CONTENDED else ' '}"
            f"{_m(k['numpy_updates_per_s']):>9s} "
            f"{npy.get('method', '-'):>7s} "
            f"{'-' if ratio is None else f'{ratio:7.2f}x':>8s} "
            f"{'-' if sp is None else f'{sp:5.2f}':>5s} {'-' if eff is None else f'{eff:5.2f}':>5s}"
            f"  {'; '.join(by_entry.get(key, []))}")
    for k in kernels:
        if "elastic_over_rigid_cost" in k:
            lines.append(f"{k['kernel']} {k['nx']}x{k['ny']} {k['threads']}t: "
                         f"{k['elastic_over_rigid_cost']:.2f}x the rigid kernel's time "
                         f"(rigid {k['rigid_updates_per_s'] / 1e6:.1f} M/s in the same run, "
                         f"{k['carcass_iterations_per_step']:.2f} carcass iterations per step"
                         f"{_steady_note(k)}; issue 14 aims at <= 2x)")
    if any(k["cpu_share"] < CONTENDED for k in kernels):
        lines.append(f"! cpu share < {CONTENDED}: the measurement shared its cores with other "
                     "processes (at 2 threads ~0.5 = one core was busy elsewhere), or the "
                     "kernel ran fewer threads than asked (small grids run on one thread "
                     "since bdd8026)")
    return "\n".join(lines)


def summary(results: dict) -> str:
    out = []
    m = results["machine"]
    out.append(f"treadsim benchmarks  {m['date_utc']}  {m['cpu'].get('model_name', '?')}, "
               f"{m['logical_cpus']} logical CPUs, Python {m['python']}, numpy {m['numpy']}, "
               f"numba {m['numba']} ({results.get('threading_layer')}), "
               f"load average at start {m.get('load_average_at_start')}")
    ks = results.get("kernels_source") or {}
    if ks:
        changed = ks.get("sha256_at_end", ks["sha256"]) != ks["sha256"]
        out.append(f"kernels: {ks['revision']} ({ks['path']}, sources sha256 "
                   f"{ks['sha256'][:12]}{', CHANGED DURING THE RUN' if changed else ''})"
                   f"; commit {m.get('git_commit', '')[:10]}")
    bg = results.get("background") or {}
    if bg.get("busy_cores_before_start") is not None:
        out.append(f"other processes used {bg['busy_cores_before_start']:.2f} cores just before "
                   f"the start (waited {bg['waited_s']:.0f} s for < {bg['threshold_cores']})")
    if results.get("first_call_in_process_s") is not None:
        out.append(f"first kernel call in this process: {results['first_call_in_process_s']:.2f} s"
                   f" ({results.get('first_call_in_process_kind', '')})")
    c = results.get("compile")
    if c:
        cold, cached = c.get("cold", {}), c.get("cached", {})
        if "first_call_s" in cold:
            out.append(f"compile (fresh process, empty cache): first call "
                       f"{cold['first_call_s']:.2f} s, import {cold['import_s']:.2f} s; "
                       f"from the cache: first call "
                       f"{cached.get('first_call_s', float('nan')):.3f} s; warm call "
                       f"{cold['warm_call_s'] * 1e6:.0f} us; exponential after coulomb "
                       f"{cold['first_exponential_call_s'] * 1e3:.2f} ms (no recompilation)")
    out.append("")
    out.append("kernel throughput, bristle updates/s = nx * rows * steps / median time "
               "(steps = 2 nx); cpu-rate (1 thread) = the same per second of the thread's CPU "
               "time; rows < ny: a subset of the rows was timed; NumPy 'windows': 3 windows of "
               "steps timed and scaled (see JSON); cpu = CPU time / (wall x threads)")
    out.append(kernel_table(results.get("kernels", []), results.get("targets", [])))
    for k in results.get("thermal", []):
        ratio, cpu = k["thermal_over_rigid_cost"], k.get("thermal_over_rigid_cpu_cost")
        judged = cpu if cpu is not None and k["cpu_share"] < CONTENDED else ratio
        out.append(f"{k['kernel']} {k['nx']}x{k['ny']} {k['threads']}t: {ratio:.2f}x the time "
                   f"of rigid-exponential without a thermal state"
                   f"{'' if cpu is None else f' ({cpu:.2f}x its CPU time)'} (same run: "
                   f"{k['updates_per_s'] / 1e6:.1f} vs {k['rigid_updates_per_s'] / 1e6:.1f} M "
                   f"upd/s, cpu {k['cpu_share']:.2f}); {k['modes']} modes, "
                   f"{k['memory_per_bristle_bytes']} B per bristle; issue 13 aims at <= 2x: "
                   f"{'met' if judged <= THERMAL_TARGET else 'MISSED'}"
                   f"{' (by CPU time: contended)' if judged is cpu and cpu is not None else ''}")
    hw = results.get("hardware_limit")
    if hw:
        r = hw["rates"]
        out.append("")
        out.append("hardware (1 thread, no memory traffic): scalar add/mul "
                   f"{r['scalar_addmul_per_s']['rate'] / 1e9:.2f} G/s, div "
                   f"{r['scalar_div_per_s']['rate'] / 1e9:.3f} G/s, sqrt "
                   f"{r['scalar_sqrt_per_s']['rate'] / 1e9:.3f} G/s; vector FMA "
                   f"{r['vector_fma_per_s']['rate'] / 1e9:.1f} G lanes/s "
                   f"({r['vector_fma_per_s']['packed_code']}), div "
                   f"{r['vector_div_per_s']['rate'] / 1e9:.2f}, sqrt "
                   f"{r['vector_sqrt_per_s']['rate'] / 1e9:.2f} G lanes/s")
        for g in hw.get("per_grid", []):
            lim = g["limit"]
            out.append(
                f"  rigid-coulomb {g['nx']}x{g['ny']} 1 thread, {lim.get('path', '')} path: "
                f"stick {lim['stick_fraction']:.2f}, "
                f"{lim['ops_per_update_as_compiled']['addmul']:.1f} add/mul + "
                f"{lim['ops_per_update_as_compiled']['div']:.2f} div + "
                f"{lim['ops_per_update_as_compiled']['sqrt']:.2f} sqrt per update -> scalar "
                f"limit {lim['scalar_limit_updates_per_s'] / 1e6:.0f} M/s "
                f"({lim.get('bound_by', '')}; no overlap "
                f"{lim['scalar_limit_no_overlap_updates_per_s'] / 1e6:.0f}), kernel reaches "
                f"{100 * lim['fraction_of_scalar_limit']:.0f} % "
                f"({100 * lim['fraction_of_scalar_limit_no_overlap']:.0f} %); SIMD+FMA limit "
                f"{lim['vector_limit_updates_per_s'] / 1e6:.0f} M/s "
                f"({100 * lim['fraction_of_vector_limit']:.1f} %)")
    cf = results.get("closed_form")
    if cf:
        parts = [f"{k} {v['ns_per_point']:.1f}" for k, v in cf.items() if isinstance(v, dict)]
        out.append("")
        out.append(f"closed form, ns per point ({cf['points']:.0e} points): " + ", ".join(parts))
    e = results.get("end_to_end")
    if e:
        out.append("")
        cold = e["cold"]
        out.append(f"treadsim run {e['scenario']} --no-plots: cold {cold['wall_s']:.2f} s wall "
                   f"(solver {cold.get('solver_run_s', float('nan')):.2f} s, compile "
                   f"{cold.get('solver_compile_s', float('nan')):.2f} s); warm median "
                   f"{e['warm']['median_wall_s']:.2f} s (spread {e['warm']['spread']:.2f}, "
                   f"solver {e['warm'].get('median_solver_run_s', float('nan')):.2f} s, spread "
                   f"{e['warm'].get('solver_run_spread', float('nan')):.2f}); warm --threads 1 "
                   f"{e['warm_one_thread']['median_wall_s']:.2f} s (solver "
                   f"{e['warm_one_thread'].get('median_solver_run_s', float('nan')):.2f} s); "
                   f"warm with plots {e['warm_with_plots']['wall_s']:.2f} s")
        s = e["sweep_91_points_200x20"]
        out.append(f"91-point sweep, 200 x 20 grid, warm: median {s['median_wall_s']:.2f} s wall "
                   f"(spread {s['spread']:.2f}), solver "
                   f"{s.get('median_solver_run_s', float('nan')):.2f} s (spread "
                   f"{s.get('solver_run_spread', float('nan')):.2f})")
    mem = results.get("memory")
    if mem and "peak_rss_MiB" in mem:
        out.append("")
        out.append(f"memory, rigid-coulomb 1000 x 200 (one 2-pass call): peak RSS "
                   f"{mem['peak_rss_MiB']:.0f} MiB (baseline process "
                   f"{mem['baseline_rss_MiB']:.0f} MiB, +{mem['increase_MiB']:.0f} MiB; "
                   f"kernel arrays {mem['array_MiB']:.0f} MiB)"
                   f"; that full-grid call ran at {mem['full_grid_updates_per_s'] / 1e6:.1f} M/s "
                   f"on {mem['case']['threads']} threads")
    t = results.get("targets", [])
    if t:
        met = sum(x["met"] for x in t)
        out.append("")
        out.append(f"targets of issue 6: {met} of {len(t)} checks met")
        for x in t:
            if not x["met"]:
                v = (f"{x['value'] / 1e6:.1f} M/s" if x["unit"] == "updates/s"
                     else f"{x['value']:.2f}x")
                thr = (f"{x['threshold'] / 1e6:.0f} M/s" if x["unit"] == "updates/s"
                       else f"{x['threshold']}x")
                note = (f" (contended: cpu share {x['cpu_share']:.2f})" if x.get("contended")
                        else "")
                out.append(f"  MISSED {x['target']:18s} {x['kernel']} {x['nx']}x{x['ny']} "
                           f"{x['threads']}t: {v} < {thr}{note}")
    out.append("")
    out.append(f"total {results.get('runtime_s', 0):.0f} s; JSON: {results.get('json_path')}")
    return "\n".join(out)
