"""Prototype (not iisim code): ways to speed up inference at scale, each measured against
today's likelihood on the 50-telescope benchmark array (735,000 points).

Sections (numbers printed and written to benchmarks/results_proto_infer.json):

A. today: ln L per model value, split into the |V|^2 model and the two sums;
B. the sums as BLAS products (``(mu * mu) @ w``) instead of ``einsum``;
C. the |V|^2 kernel: scipy's J1, float32, a tabulated piecewise polynomial (numpy), and a
   fused numba kernel (tabulated |V|^2 + R(t) + the sums in one pass), with their errors;
D. exact compression (points sharing (t, |b|)): how much it saves on the random benchmark
   array and on a regular grid;
E. the per-time reduction: the data at time t depend on theta only through R(t), so
   ln L = const - 1/2 sum_t [W_t(R_t) - 2 G_t(R_t)] with per-time functions
   W_t(R) = sum_b w_b f(k_b R)^2, G_t(R) = sum_b g_b f(k_b R); each is a Chebyshev series
   in R on the range the sampler explores. Cost per call: n_times x degree instead of
   n_points. Accuracy checked against the exact ln L at the importance draws;
F. importance draws set by the effective sample size reached (ESS for N draws);
G. today's Laplace fit and Cramer-Rao cost at 735k points;
I. end to end: the default infer() flow with the reduction (see :func:`end_to_end`), at
   114k and 735k points, against today's recorded time, ln Z, ln B and std/CR.

The machine is shared (2 cores, other jobs): per-value costs are medians of repeats.

    .venv/bin/python benchmarks/proto_infer.py [--sections ABCDEFG]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy.special import j1

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def timed(fn, repeats=5, min_time=0.2, clock=time.process_time):
    """Median seconds per call of fn() over ``repeats`` batches of >= min_time.

    CPU time of this process by default: on the shared machine it is far steadier than
    wall time for single-threaded code (run with OPENBLAS_NUM_THREADS=1); pass
    ``clock=time.perf_counter`` for multi-threaded code."""
    fn()
    per = []
    for _ in range(repeats):
        n, start = 0, clock()
        while True:
            fn()
            n += 1
            el = clock() - start
            if el >= min_time:
                break
        per.append(el / n)
    return statistics.median(per)


# ----------------------------------------------------------------------- problem

def problem(n_telescopes=50):
    import iisim
    from bench_simulate import array_scenario
    from iisim.inference.api import build

    scenario = array_scenario(n_telescopes)
    table = iisim.simulate(scenario)
    like, prior = build(table, scenario)
    return scenario, table, like, prior


def proposal_draws(like, prior, n, seed=1):
    """Laplace fit and n Student-t draws from it (today's importance proposal)."""
    from scipy import stats

    from iisim.inference import importance

    t0 = time.perf_counter()
    fit = importance.laplace_fit(like, prior, seed=seed)
    fit_s = time.perf_counter() - t0
    q = stats.multivariate_t(loc=fit.theta, shape=fit.cov, df=importance.DOF)
    draws = np.asarray(q.rvs(size=n, random_state=np.random.default_rng(seed)))
    return fit, fit_s, draws, q


# ----------------------------------------------------------------------- kernels

def vis2_ud(x):
    """Today's uniform-disk |V|^2 of x (iisim.physics.visibility)."""
    from iisim.physics.visibility import _j1_over_x

    return (2.0 * _j1_over_x(x)) ** 2


class Tabulated:
    """f(x) = (2 J1(x)/x)^2 as a piecewise polynomial: segments of width h on [0, x_max],
    degree ``deg`` in the local coordinate t in [-1, 1] (Chebyshev fit, power basis)."""

    def __init__(self, x_max, h=0.25, deg=11):
        self.h, self.deg = h, deg
        nseg = int(np.ceil(x_max / h)) + 1
        nodes = np.cos(np.pi * (np.arange(deg + 1) + 0.5) / (deg + 1))
        coefs = np.empty((nseg, deg + 1))
        for s in range(nseg):
            xs = (s + 0.5 * (nodes + 1)) * h
            cheb = np.polynomial.chebyshev.chebfit(nodes, vis2_ud(xs), deg)
            coefs[s] = np.polynomial.chebyshev.cheb2poly(cheb)
        self.coefs = coefs
        self.x_max = nseg * h

    def __call__(self, x):
        seg = np.minimum((x / self.h).astype(np.int64), len(self.coefs) - 1)
        t = 2.0 * (x / self.h - seg) - 1.0
        c = self.coefs
        out = c[seg, self.deg]
        for k in range(self.deg - 1, -1, -1):
            out = out * t + c[seg, k]
        return out


def numba_kernels(tab: Tabulated):
    """Fused loglike sums with numba: R(t) from (R, R1, R2) and the basis, x = k R, the
    tabulated |V|^2, and sum g f, sum w f^2 in one pass; rows in parallel."""
    import numba

    coefs = tab.coefs
    h = tab.h
    deg = tab.deg
    nseg = coefs.shape[0]

    @numba.njit(parallel=True, fastmath=False, cache=False)
    def sums(theta, s, c, k, g, w):
        n, m = theta.shape[0], k.size
        mg = np.zeros(n)
        mmw = np.zeros(n)
        for r in numba.prange(n):
            r0, r1, r2 = theta[r, 0], theta[r, 1], theta[r, 2]
            a, b = 0.0, 0.0
            for i in range(m):
                x = k[i] * (r0 + r1 * s[i] + r2 * c[i])
                u = x / h
                seg = int(u)
                if seg >= nseg:
                    seg = nseg - 1
                t = 2.0 * (u - seg) - 1.0
                f = coefs[seg, deg]
                for j in range(deg - 1, -1, -1):
                    f = f * t + coefs[seg, j]
                a += g[i] * f
                b += w[i] * f * f
            mg[r] = a
            mmw[r] = b
        return mg, mmw

    return sums


# ----------------------------------------------------------------------- per-time reduction

class PerTimeReduction:
    """ln L through per-time Chebyshev series of W_t(R) and G_t(R) (see module doc).

    Valid when the model at time t depends on theta only through R(t) (P, t0, u_ld fixed;
    norm would add a factor norm^2 on W and norm on G). Rows whose R(t) leave the fitted
    range are flagged (the caller evaluates them exactly).
    """

    def __init__(self, like, r_lo, r_hi, degree=24):
        model = like.model
        self.like = like
        t_u, inv = np.unique(model.t_mjd, return_inverse=True)
        self.t_u, self.inv = t_u, inv.ravel()
        nt = t_u.size
        self.k = np.pi * 2.0 / model.distance_ls * model.baseline_m / model.wavelength_m
        lo, hi = np.broadcast_to(r_lo, nt), np.broadcast_to(r_hi, nt)
        self.mid, self.half = 0.5 * (hi + lo), 0.5 * (hi - lo)
        n = degree + 1
        nodes = np.cos(np.pi * (np.arange(n) + 0.5) / n)                   # (n,)
        w, g = like.inv_var, like.data * like.inv_var
        # points grouped by time (sorted once), per-time sums by reduceat, one node at a
        # time so that memory stays O(points)
        order = np.argsort(self.inv, kind="stable")
        starts = np.flatnonzero(np.r_[True, np.diff(self.inv[order]) != 0])
        k_s, w_s, g_s, inv_s = self.k[order], w[order], g[order], self.inv[order]
        wt = np.empty((nt, n))
        gt = np.empty((nt, n))
        for j in range(n):
            r_node = (self.mid + self.half * nodes[j])[inv_s]
            f = vis2_ud(k_s * r_node)
            wt[:, j] = np.add.reduceat(w_s * f * f, starts)
            gt[:, j] = np.add.reduceat(g_s * f, starts)
        # Chebyshev coefficients by the discrete cosine transform at the nodes
        j = np.arange(n)
        tmat = np.cos(np.outer(j, np.pi * (np.arange(n) + 0.5) / n)) * (2.0 / n)
        tmat[0] /= 2.0
        self.cw = wt @ tmat.T                                               # (nt, n)
        self.cg = gt @ tmat.T
        phase = 2 * np.pi * (t_u - model.values["t0"]) / model.values["P"]
        self.basis = np.stack([np.ones(nt), np.sin(phase), np.cos(phase)])  # (3, nt)

    def radius(self, theta):
        return theta @ self.basis                                            # (n, nt)

    def sums(self, theta):
        u = (self.radius(theta) - self.mid) / self.half
        inside = np.all(np.abs(u) <= 1.0, axis=1)
        return _clenshaw(self.cg, u), _clenshaw(self.cw, u), inside

    def loglike_batch(self, theta):
        mg, mmw, inside = self.sums(np.atleast_2d(theta))
        ll = self.like.norm_const - 0.5 * (self.like._d2 - 2.0 * mg + mmw)
        return ll, inside


def _clenshaw(coef, u):
    """sum_t sum_j coef[t, j] T_j(u[:, t]) for u (n, nt): (n,)."""
    b1 = np.zeros_like(u)
    b2 = np.zeros_like(u)
    u2 = 2.0 * u
    for j in range(coef.shape[1] - 1, 0, -1):
        b1, b2 = coef[:, j] + u2 * b1 - b2, b1
    return np.sum(coef[:, 0] + u * b1 - b2, axis=1)


# ----------------------------------------------------------------------- sections

def section_a_b(like, draws, out):
    """Today's per-value cost and its split; BLAS sums."""
    m = like.model.ndata
    rows = draws[:16]
    total = timed(lambda: like.loglike_batch(rows), repeats=3, min_time=1.0)
    ns_total = total / (len(rows) * m) * 1e9
    ns_total_wall = timed(lambda: like.loglike_batch(rows), repeats=3, min_time=1.0,
                          clock=time.perf_counter) / (len(rows) * m) * 1e9
    # split, on cache-sized blocks as today's code evaluates them (one row x 65,536 values)
    step, blocks = like._blocks()
    c, sub = blocks[0]
    th = rows[:step]
    mu = sub.evaluate(th)[0]
    n_el = mu.size
    t_model = timed(lambda: sub.evaluate(th)) / n_el * 1e9
    g, w = like._g[c], like._w[c]
    t_einsum = timed(lambda: (mu @ g, np.einsum("ij,ij,j->i", mu, mu, w))) / n_el * 1e9
    t_blas = timed(lambda: (mu @ g, (mu * mu) @ w)) / n_el * 1e9
    # the same sums on larger blocks (BLAS gemv/gemm on (64, 11,484))
    wide = like._eval.at(like._eval.t_mjd[:11_484], like._eval.baseline_m[:11_484])
    mu64 = wide.evaluate(draws[:64])[0]
    g64, w64 = like._g[:11_484], like._w[:11_484]
    t_einsum64 = timed(lambda: (mu64 @ g64, np.einsum("ij,ij,j->i", mu64, mu64, w64))
                       ) / mu64.size * 1e9
    t_blas64 = timed(lambda: (mu64 @ g64, (mu64 * mu64) @ w64)) / mu64.size * 1e9
    # in context: today's loop with both sums as einsum (no BLAS call, so no BLAS threads)
    def sums_einsum(theta):
        mg, mmw = np.zeros(len(theta)), np.zeros(len(theta))
        for c, sub in blocks:
            mu, r = sub.evaluate(theta)
            mg += np.einsum("ij,j->i", mu, like._g[c])
            mmw += np.einsum("ij,ij,j->i", mu, mu, like._w[c])
        return mg, mmw

    t_noblas = timed(lambda: [sums_einsum(row[None, :]) for row in rows], repeats=3,
                     min_time=1.0) / (len(rows) * m) * 1e9
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "default")
    out[f"A_today_openblas_threads_{threads}"] = {
                      "points": m, "ns_per_value_loglike_batch": ns_total,
                      "ns_per_value_loglike_batch_wall": ns_total_wall,
                      "ns_per_value_loop_without_blas": t_noblas,
                      "openblas_threads_env": os.environ.get("OPENBLAS_NUM_THREADS"),
                      "ns_per_value_model": t_model, "ns_per_value_sums_einsum": t_einsum,
                      "block": list(mu.shape)}
    out["B_blas_sums"] = {"ns_per_value_einsum": t_einsum, "ns_per_value_blas": t_blas,
                          "ns_per_value_einsum_64rows": t_einsum64,
                          "ns_per_value_blas_64rows": t_blas64}
    print(f"A today (OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}): "
          f"{ns_total:.1f} ns per model value in loglike_batch at {m} points (model "
          f"{t_model:.1f}, sums {t_einsum:.1f} ns on {mu.shape} blocks, hot); the same loop "
          f"with mu @ g as einsum (no BLAS): {t_noblas:.1f} ns; wall clock: "
          f"{ns_total_wall:.1f} ns")
    print(f"B sums: einsum {t_einsum:.2f} -> BLAS {t_blas:.2f} ns/value on {mu.shape}; "
          f"(64 x 11484): einsum {t_einsum64:.2f} -> BLAS {t_blas64:.2f} ns/value")


def section_c(like, draws, out):
    """|V|^2 kernels on the benchmark array's x values."""
    model = like.model
    k = np.pi * 2.0 / model.distance_ls * model.baseline_m / model.wavelength_m
    r = model.radius(draws[:1])[0]
    x_all = k * r
    x = x_all[:65_536].copy()
    exact = vis2_ud(x)
    res = {"x_max": float(x_all.max())}
    t_today = timed(lambda: vis2_ud(x)) / x.size * 1e9
    t_j1 = timed(lambda: j1(x)) / x.size * 1e9
    x32 = x.astype(np.float32)
    t_32 = timed(lambda: (2.0 * j1(x32) / x32) ** 2) / x.size * 1e9
    err_32 = float(np.max(np.abs((2.0 * j1(x32) / x32) ** 2 - exact)))
    tab = Tabulated(1.6 * x_all.max())
    t_tab = timed(lambda: tab(x)) / x.size * 1e9
    err_tab = float(np.max(np.abs(tab(x) - exact)))
    xs_dense = np.linspace(0, 1.5 * x_all.max(), 2_000_001)
    err_tab_dense = float(np.max(np.abs(tab(xs_dense) - vis2_ud(xs_dense))))
    res.update(ns_today=t_today, ns_scipy_j1_only=t_j1, ns_float32=t_32,
               max_abs_err_float32=err_32, ns_tabulated_numpy=t_tab,
               max_abs_err_tabulated=err_tab, max_abs_err_tabulated_dense=err_tab_dense,
               tabulated={"h": tab.h, "degree": tab.deg, "segments": len(tab.coefs)})
    print(f"C kernel (ns/value): today {t_today:.1f} (scipy j1 alone {t_j1:.1f}); "
          f"float32 {t_32:.1f} (max err {err_32:.1e}); tabulated numpy {t_tab:.1f} "
          f"(max err {err_tab_dense:.1e})")
    try:
        import numba
    except ImportError:
        print("C numba: not installed")
        out["C_kernel"] = res
        return
    sums = numba_kernels(tab)
    phase = 2 * np.pi * (model.t_mjd - model.values["t0"]) / model.values["P"]
    s, c = np.sin(phase), np.cos(phase)
    g, w = like.data * like.inv_var, like.inv_var
    th = np.ascontiguousarray(draws[:16])
    t0 = time.perf_counter()
    sums(th[:1], s, c, k, g, w)
    compile_s = time.perf_counter() - t0
    t_nb = timed(lambda: sums(th, s, c, k, g, w), repeats=3, min_time=0.5,
                 clock=time.perf_counter)
    ns_nb = t_nb / (len(th) * k.size) * 1e9
    mg, mmw = sums(th, s, c, k, g, w)
    ll_nb = like.norm_const - 0.5 * (like._d2 - 2 * mg + mmw)
    ll_ref = like.loglike_batch(th)
    res.update(numba_version=numba.__version__, ns_numba_fused_2threads=ns_nb,
               numba_compile_s=compile_s,
               numba_max_abs_dlnL=float(np.max(np.abs(ll_nb - ll_ref))))
    numba.set_num_threads(1)
    t_nb1 = timed(lambda: sums(th, s, c, k, g, w), repeats=3, min_time=0.5,
                  clock=time.perf_counter)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    res["ns_numba_fused_1thread"] = t_nb1 / (len(th) * k.size) * 1e9
    print(f"C numba fused (R(t), tabulated |V|^2, sums): {ns_nb:.2f} ns/value on 2 threads, "
          f"{res['ns_numba_fused_1thread']:.2f} on 1 (compile {compile_s:.1f} s); "
          f"max |d ln L| {res['numba_max_abs_dlnL']:.1e}")
    out["C_kernel"] = res


def section_d(like, out):
    """Exact compression: distinct (t, |b|) pairs."""
    from bench_simulate import array_scenario  # noqa: F401 - same array as the benchmark

    import iisim

    model = like.model
    key = np.stack([model.t_mjd, np.round(model.baseline_m * 1e9)], axis=1)
    n_distinct = len(np.unique(key, axis=0))
    res = {"random_50": {"points": model.ndata, "distinct": n_distinct}}
    # a regular 8 x 8 grid of 64 telescopes, 40 m apart (CTAO-sized, most redundant case)
    import copy

    from iisim.scenario.load import read_source

    raw = copy.deepcopy(read_source("polaris-tactic"))
    raw["apertures"]["telescope"] = [
        {"name": f"G{i}{j}", "east_m": 40.0 * i, "north_m": 40.0 * j, "up_m": 0.0,
         "area_m2": 2.0, "diameter_m": 0.0} for i in range(8) for j in range(8)]
    grid = iisim.load_scenario(raw)
    tab = iisim.simulate(grid)
    key = np.stack([np.asarray(tab["mjd"]), np.round(np.asarray(tab["uv_dist"]) * 1e9)], 1)
    res["grid_8x8"] = {"points": len(tab), "distinct": len(np.unique(key, axis=0))}
    for name, r in res.items():
        r["ratio"] = r["points"] / r["distinct"]
    out["D_compression"] = res
    print(f"D exact compression: random 50-telescope array {res['random_50']['ratio']:.3f}x; "
          f"8x8 grid (64 telescopes, 40 m) {res['grid_8x8']['ratio']:.1f}x "
          f"({res['grid_8x8']['distinct']} distinct of {res['grid_8x8']['points']})")


def section_e(like, fit, draws, out):
    """Per-time reduction: setup, cost per call, accuracy against the exact ln L."""
    theta = np.ascontiguousarray(draws)
    model = like.model
    res = {}
    exact_rows = theta[:64]
    t_exact = timed(lambda: like.loglike_batch(exact_rows), repeats=3, min_time=1.0)
    ll_exact = like.loglike_batch(exact_rows)
    res["exact_s_per_call"] = t_exact / len(exact_rows)
    # range of R(t) the proposal explores: +-N proposal std around the fit (per time)
    t_u = np.unique(model.t_mjd)
    phase = 2 * np.pi * (t_u - model.values["t0"]) / model.values["P"]
    a = np.stack([np.ones_like(t_u), np.sin(phase), np.cos(phase)], 1)
    r_fit = a @ fit.theta
    r_std = np.sqrt(np.einsum("ti,ij,tj->t", a, fit.cov, a))
    for width, degree in ((15, 12), (15, 16), (15, 24), (30, 24)):
        t0 = time.perf_counter()
        red = PerTimeReduction(like, r_fit - width * r_std, r_fit + width * r_std, degree)
        setup = time.perf_counter() - t0
        per = timed(lambda: red.loglike_batch(theta), repeats=3) / len(theta)
        ll, inside = red.loglike_batch(exact_rows)
        _, inside_all = red.loglike_batch(theta)
        err = float(np.max(np.abs(ll - ll_exact)[inside[: len(exact_rows)]]))
        res[f"pm{width}std_deg{degree}"] = {
            "setup_s": setup, "s_per_call": per, "speedup_per_call": res["exact_s_per_call"]
            / per, "max_abs_dlnL": err, "fraction_of_draws_inside": float(inside_all.mean())}
        print(f"E per-time reduction (+-{width} proposal std, degree {degree}): setup "
              f"{setup:.2f} s, {per * 1e6:.1f} us/call against {t_exact / 64 * 1e3:.1f} ms "
              f"exact ({res['exact_s_per_call'] / per:.0f}x); max |d ln L| {err:.1e}; "
              f"{inside_all.mean() * 100:.3f} % of {len(theta)} draws inside")
    # the same over the whole prior range of R(t) (for nested sampling): R in
    # [0.5, 1.5] R0 and |R1|, |R2| <= 0.3 R0 give R(t) in [0.5 R0 - 0.42 R0, ...]: use the
    # positive part that the data can support
    r0 = model.values["R"]
    for degree in (64, 96, 128):
        t0 = time.perf_counter()
        red = PerTimeReduction(like, np.full(t_u.size, 0.3 * r0),
                               np.full(t_u.size, 1.9 * r0), degree)
        setup = time.perf_counter() - t0
        per = timed(lambda: red.loglike_batch(theta), repeats=3) / len(theta)
        ll, inside = red.loglike_batch(exact_rows)
        err = float(np.max(np.abs(ll - ll_exact)))
        res[f"prior_range_deg{degree}"] = {"setup_s": setup, "s_per_call": per,
                                           "max_abs_dlnL": err}
        print(f"E per-time reduction over R(t) in [0.3, 1.9] R (degree {degree}): setup "
              f"{setup:.2f} s, {per * 1e6:.1f} us/call, max |d ln L| {err:.1e}")
    out["E_per_time"] = res


def section_f(like, prior, fit, out):
    """ESS reached for N importance draws (the pulsating and the static model)."""
    from iisim.inference import compare, importance

    res = {}
    t_u = np.unique(like.model.t_mjd)
    phase = 2 * np.pi * (t_u - like.model.values["t0"]) / like.model.values["P"]
    a = np.stack([np.ones_like(t_u), np.sin(phase), np.cos(phase)], 1)
    r_fit = a @ fit.theta
    r_std = np.sqrt(np.einsum("ti,ij,tj->t", a, fit.cov, a))
    red = PerTimeReduction(like, r_fit - 30 * r_std, r_fit + 30 * r_std, 24)

    def fast(theta):
        ll, inside = red.loglike_batch(theta)
        if not inside.all():
            ll[~inside] = like.loglike_batch(theta[~inside])
        return ll

    for n in (500, 1000, 2000, 4000, 8000):
        rows = []
        for rep in range(3):
            run = importance.importance_sample(fast, prior.logpdf, fit.theta, fit.cov, n=n,
                                               rng=np.random.default_rng(10 + rep))
            rows.append((run.ess, run.logz, run.logz_err, run.pareto_k))
        ess, logz, err, k = (np.median([r[i] for r in rows]) for i in range(4))
        res[str(n)] = {"ess": ess, "ess_fraction": ess / n, "logz": logz, "logz_err": err,
                       "pareto_k": k, "logz_spread": float(np.ptp([r[1] for r in rows]))}
        print(f"F {n:5d} draws: ESS {ess:7.0f} ({ess / n:.2f}), ln Z {logz:.3f} +- {err:.3f}"
              f" (spread of 3 seeds {res[str(n)]['logz_spread']:.3f}), Pareto k {k:.2f}")
    out["F_ess"] = res
    slik = compare.static_likelihood(like)
    out["F_ess"]["static_points"] = slik.model.ndata


def section_g(like, prior, out):
    """Today's Laplace fit and Cramer-Rao cost."""
    from iisim.inference import importance
    from iisim.inference.fisher import cramer_rao

    t0 = time.perf_counter()
    fit = importance.laplace_fit(like, prior, seed=1)
    t_fit = time.perf_counter() - t0
    t0 = time.perf_counter()
    cramer_rao(like.model, like.sigma, fit.theta)
    t_cr = time.perf_counter() - t0
    out["G_fit"] = {"laplace_fit_s": t_fit, "nfev_equiv": fit.nfev, "cramer_rao_s": t_cr}
    print(f"G Laplace fit {t_fit:.1f} s ({fit.nfev} model evaluations), Cramer-Rao "
          f"{t_cr:.2f} s at {like.model.ndata} points")
    return fit


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sections", default="ABCDEFGI")
    args = parser.parse_args(argv)
    out_path = HERE / "results_proto_infer.json"
    out = json.loads(out_path.read_text()) if out_path.exists() else {}
    _, _, like, prior = problem(50)
    fit, fit_s, draws, _ = proposal_draws(like, prior, 4000)
    if "G" in args.sections:
        section_g(like, prior, out)
    if "A" in args.sections or "B" in args.sections:
        section_a_b(like, draws, out)
    if "C" in args.sections:
        section_c(like, draws, out)
    if "D" in args.sections:
        section_d(like, out)
    if "E" in args.sections:
        section_e(like, fit, draws, out)
    if "F" in args.sections:
        section_f(like, prior, fit, out)
    if "I" in args.sections:
        section_i(out)
    out_path.write_text(json.dumps(out, indent=2, default=float) + "\n")


# ----------------------------------------------------------------------- end to end

def end_to_end(scenario, table, seed=100):
    """The default infer() flow (Laplace fit, importance sampling, static model, ln B) with
    the per-time reduction, timed as a whole; compared with today's recorded numbers.

    1. least squares (today's code) on every 16th point: a start and a covariance;
    2. the reduction on +-30 std of R(t) around it (std of the full data = subsample / 4);
    3. the mode on the reduced ln L (Nelder-Mead, each call ~0.1 ms), the covariance from
       today's exact Fisher matrix there;
    4. importance sampling (4000 draws, today's code) with the reduced ln L, rows outside
       the range evaluated exactly;
    5. the static model on the same reduction (R(t) = R), 2000 draws; ln B.
    """
    from scipy import optimize

    from iisim.inference import importance
    from iisim.inference.api import build
    from iisim.inference.fisher import covariance, cramer_rao
    from iisim.inference.priors import JointPrior
    from iisim.inference import compare

    t_start = time.perf_counter()
    like, prior = build(table, scenario)
    sub = table[::16]
    slike, _ = build(sub, scenario)
    fit0 = importance.laplace_fit(slike, prior, seed=seed)
    t_fit0 = time.perf_counter() - t_start

    model = like.model
    t_u = np.unique(model.t_mjd)
    phase = 2 * np.pi * (t_u - model.values["t0"]) / model.values["P"]
    a = np.stack([np.ones_like(t_u), np.sin(phase), np.cos(phase)], 1)
    r_fit = a @ fit0.theta
    r_std = np.sqrt(np.einsum("ti,ij,tj->t", a, fit0.cov / 16.0, a))
    # the static model's R lies between the pulsating R(t) values: widen to cover it
    lo = np.minimum(r_fit - 30 * r_std, fit0.theta[0] - 30 * r_std.max())
    hi = np.maximum(r_fit + 30 * r_std, fit0.theta[0] + 30 * r_std.max())
    red = PerTimeReduction(like, lo, hi, 16)
    t_red = time.perf_counter() - t_start

    def fast(theta):
        theta = np.atleast_2d(theta)
        full = np.zeros((len(theta), 3))
        full[:, : theta.shape[1]] = theta
        ll, inside = red.loglike_batch(full)
        if not inside.all():
            ll[~inside] = (like if theta.shape[1] == 3 else
                           static).loglike_batch(theta[~inside])
        return ll

    static = compare.static_likelihood(like)
    sprior = JointPrior.for_model(static.model, scenario.inference.priors, scenario.star)
    rng_p, rng_s = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    out = {}
    for name, lik, pri, x0, n in (("pulsating", like, prior, fit0.theta, 4000),
                                  ("static", static, sprior, fit0.theta[:1], 2000)):
        sol = optimize.minimize(lambda x: -fast(x[None, :])[0], x0, method="Nelder-Mead",
                                options={"xatol": 1e-10, "fatol": 1e-6, "maxiter": 4000})
        cov = covariance(lik.model, lik.sigma, sol.x, lik.name)
        run = importance.importance_sample(fast, pri.logpdf, sol.x, cov, n=n,
                                           rng=rng_p if name == "pulsating" else rng_s)
        ok, why = importance.diagnose(None, run)
        samples = run.equal_weight(rng_p if name == "pulsating" else rng_s)
        out[name] = {"logz": run.logz, "logz_err": run.logz_err, "ess": run.ess,
                     "pareto_k": run.pareto_k, "ok": ok, "nfev_mode": sol.nfev,
                     "std": samples.std(axis=0, ddof=1).tolist(),
                     "mean": samples.mean(axis=0).tolist()}
    cr = cramer_rao(model, like.sigma, np.array(out["pulsating"]["mean"]))
    wall = time.perf_counter() - t_start
    out.update(wall_s=wall, subsample_fit_s=t_fit0, reduction_ready_s=t_red,
               ln_bayes=out["pulsating"]["logz"] - out["static"]["logz"],
               std_over_cr=(np.array(out["pulsating"]["std"]) /
                            np.array([cr[n] for n in model.names])).tolist())
    return out


def section_i(out):
    import iisim

    from bench_simulate import array_scenario

    today = json.loads((HERE / "today_scale.json").read_text())["cases"]
    res = {}
    for case, n_tel in (("infer-114k", 20), ("infer-735k", 50)):
        scenario = array_scenario(n_tel)
        table = iisim.simulate(scenario)
        runs = [end_to_end(scenario, table, seed=100 + k) for k in range(3)]
        best = runs[1]
        walls = [r["wall_s"] for r in runs]
        t = today[case]
        res[case] = {"wall_s_all": walls, "wall_s": statistics.median(walls), "run": best,
                     "today_wall_s": t["wall_s"], "today_logz": t["logz"],
                     "today_ln_bayes": t["ln_bayes"]}
        p = best["pulsating"]
        print(f"I {case}: {statistics.median(walls):.2f} s (runs "
              + ", ".join(f"{w:.2f}" for w in walls) + f"; today {t['wall_s']:.0f} s); "
              f"ln Z {p['logz']:.3f} (today {t['logz']:.3f} +- {t['logz_err']:.3f}); ln B "
              f"{best['ln_bayes']:.2f} (today {t['ln_bayes']:.2f}); std/CR "
              + "/".join(f"{q:.3f}" for q in best["std_over_cr"])
              + f"; ESS {p['ess']:.0f}; subsample fit {best['subsample_fit_s']:.2f} s, "
              f"reduction ready at {best['reduction_ready_s']:.2f} s")
    out["I_end_to_end"] = res


if __name__ == "__main__":
    main()
