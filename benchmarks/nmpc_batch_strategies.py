"""How to solve the N NMPC problems of a lock-step step: measured.

    python benchmarks/nmpc_batch_strategies.py SOLVER N NOISE

Records the warm problems (parameters, shifted guess) of N lock-step
loops of 3 s of the circle (seeds 0 .. N-1), then solves every step's N
problems (a) one after the other (what ``NMPCBatch`` does), (b) with
CasADi ``Function.map(N, "thread", 2)`` of the solver, (c) as one
block-structured NLP of the N independent problems; prints CPU and wall
time per problem, the largest difference of (b) and (c) from (a), and
whether per-instance statuses are available. docs/method.md §14,
"Lock-step batches", quotes the output.
"""
import os
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import zfl_analysis as zfl  # noqa: E402
from bench_nmpc import _lockstep_run  # noqa: E402

solver, N, noise = sys.argv[1], int(sys.argv[2]), sys.argv[3]
sc = zfl.scenario("circle", T=3)
ctrl = zfl.controller("nmpc", scenario=sc, solver=solver)
pb = ctrl.problem
rec = []
orig = pb.solve
def spy(p, w0, cold=False, box=None):
    if not cold: rec.append((np.array(p), np.array(w0)))
    return orig(p, w0, cold=cold, box=box)
pb.solve = spy
_lockstep_run(ctrl, sc, list(range(N)), noise)
pb.solve = orig
steps = len(rec) // N
P = np.array([r[0] for r in rec]).reshape(steps, N, -1)
W = np.array([r[1] for r in rec]).reshape(steps, N, -1)
S = pb._solvers[0]
lbx, ubx = pb._box_dm; lbg, ubg = pb._g_bounds
def serial():
    xs = []
    for k in range(steps):
        for i in range(N):
            xs.append(np.asarray(S.call({"x0": W[k, i], "p": P[k, i], "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg})["x"]).ravel())
    return np.array(xs).reshape(steps, N, -1)
def timed(f):
    c, w = time.process_time(), time.perf_counter(); out = f(); return out, time.process_time() - c, time.perf_counter() - w
xs, cs, ws = timed(serial)
print(f"{solver} N={N} {noise}: {steps} steps; (a) serial  cpu {cs/steps/N*1e3:.3f} ms/solve wall {ws/steps/N*1e3:.3f}")
M = S.map(N, "thread", 2)
def mapped():
    xs = []
    for k in range(steps):
        out = M.call({"x0": W[k].T, "p": P[k].T, "lbx": ca.repmat(lbx, 1, N), "ubx": ca.repmat(ubx, 1, N), "lbg": ca.repmat(lbg,1,N), "ubg": ca.repmat(ubg,1,N)})
        xs.append(np.asarray(out["x"]).T)
    return np.array(xs)
xm, cm, wm = timed(mapped)
print(f"  (b) map thread 2 cpu {cm/steps/N*1e3:.3f} ms/solve wall {wm/steps/N*1e3:.3f}; max |x - serial| {np.abs(xm - xs).max():.3g}; per-instance status available: {bool(M.stats())}")
nlp, w, Psym, res, g = pb._symbolic
ff = ca.Function("f", [w, Psym], [nlp["f"]]); gf = ca.Function("g", [w, Psym], [g])
Wb = ca.SX.sym("W", pb.nw * N); Pb = ca.SX.sym("P", pb.npar * N)
fb = 0; gb = []
for i in range(N):
    wi = Wb[i*pb.nw:(i+1)*pb.nw]; pi = Pb[i*pb.npar:(i+1)*pb.npar]
    fb += ff(wi, pi); gb.append(gf(wi, pi))
from zfl_analysis.systems.controllers import nmpc_problem as m
blk = {"x": Wb, "p": Pb, "f": fb, "g": ca.vertcat(*gb)}
common = {"print_time": False, "error_on_fail": False}
if solver == "ipopt":
    B = ca.nlpsol("blk", "ipopt", blk, dict(common, ipopt=dict(m._IPOPT_WARM_OPTIONS)))
elif solver == "fatrop":
    eq = [bool(lo == hi) for lo, hi in zip(np.tile(pb.lbg, N), np.tile(pb.ubg, N))]
    try:
        B = ca.nlpsol("blk", "fatrop", blk, dict(common, structure_detection="auto", equality=eq, fatrop=dict(m._FATROP_OPTIONS)))
    except Exception as e:
        print("  (c) fatrop block NLP:", str(e).splitlines()[0][:200]); sys.exit()
else:
    lam_f, lam_g = ca.SX.sym("lf"), ca.SX.sym("lg", blk["g"].shape[0])
    resb = ca.vertcat(*[ca.Function("r",[w,Psym],[res])(Wb[i*pb.nw:(i+1)*pb.nw], Pb[i*pb.npar:(i+1)*pb.npar]) for i in range(N)])
    J = ca.jacobian(resb, Wb)
    hess = ca.Function("h", [Wb, Pb, lam_f, lam_g], [lam_f*2*ca.mtimes(J.T, J) + 1e-9*ca.DM.eye(Wb.shape[0])], ["x","p","lam_f","lam_g"], ["hess_gamma_x_x"])
    B = ca.nlpsol("blk", "sqpmethod", blk, dict(common, qpsol="qrqp", qpsol_options=dict(m._QRQP_OPTIONS), hess_lag=hess, print_header=False, print_iteration=False, print_status=False, max_iter=1))
rep = lambda d: ca.repmat(d, N, 1)
def block():
    xs = []
    for k in range(steps):
        out = B.call({"x0": W[k].ravel(), "p": P[k].ravel(), "lbx": rep(lbx), "ubx": rep(ubx), "lbg": rep(lbg), "ubg": rep(ubg)})
        xs.append(np.asarray(out["x"]).reshape(N, -1))
    return np.array(xs)
xb, cb, wb = timed(block)
print(f"  (c) block NLP    cpu {cb/steps/N*1e3:.3f} ms/solve wall {wb/steps/N*1e3:.3f}; max |x - serial| {np.abs(xb - xs).max():.3g}; status {B.stats()['return_status']}")
print("  load", os.getloadavg()[0])
