"""One heading loop analysed: prediction, exact orbits, simulations, verdict.

:func:`analyse_heading_loop` runs :func:`predict_limit_cycles`,
:func:`period_two_orbits` and :func:`simulate_heading_loop` for one
controller, ``h`` and ``D``; :class:`HeadingLoopAnalysis` compares them.
"""
import math
from dataclasses import dataclass

import numpy as np

from .loop import HeadingLoop, heading_loop
from .nonlinearity import FuzzySlice
from .prediction import DFPrediction, predict_limit_cycles
from .sampled import period_two_orbits, simulate_heading_loop

__all__ = ["HeadingLoopAnalysis", "analyse_heading_loop"]

#: Relative agreement asked of predicted and simulated cycles (issue 5).
AGREEMENT = 0.15

#: Initial heading errors (deg) of the simulations of an analysis.
DEFAULT_INITIAL_DEG = (1.0, 3.3, 10.0, 45.0, 90.0, 170.0)


@dataclass(frozen=True, eq=False)
class HeadingLoopAnalysis:
    """Prediction, exact orbits and simulations of one heading loop.

    Attributes
    ----------
    nonlinearity : FuzzySlice
    loop : HeadingLoop
    prediction : DFPrediction
        The prediction the check is made on (``method``, default the
        sampled describing function).
    classical : DFPrediction or None
        The classical describing function on the same loop, for
        reference (None when it is the prediction).
    exact : list of LimitCycle or None
        :func:`period_two_orbits` (no delay, no lag only).
    simulations : list of (float, HeadingLoopResponse, SimulatedCycle)
        Initial heading error (rad), response, what it settled into.
    """

    nonlinearity: object
    loop: HeadingLoop
    prediction: DFPrediction
    exact: list
    simulations: list
    classical: DFPrediction = None

    @property
    def attractors(self):
        """Distinct simulated outcomes (by kind, period, amplitude)."""
        seen = []
        for _, _, c in self.simulations:
            if not any(c.same_outcome(o) for o in seen):
                seen.append(c)
        return seen

    def comparison(self):
        """Predicted against simulated behaviour, row by row.

        Returns
        -------
        list of dict
            ``kind`` is one of

            * ``"cycle"``: a predicted stable cycle and the nearest sustained
              simulated one (``amplitude_error``, ``period_error``:
              relative; agrees within 15 % each);
            * ``"growth"``: the DF says oscillations grow past pi; agrees if
              a simulation's heading error passes 180 deg (it spins, or
              settles into a cycle about the backward heading, which the
              analysis about phi_e = 0 does not describe);
            * ``"settles"``: nothing predicted; agrees if every simulation
              settles;
            * ``"unpredicted"``: a sustained simulated cycle that no
              predicted cycle (within 15 %) nor the growth explains.
        """
        sustained = [c for c in self.attractors if c.sustained]
        pred = self.prediction
        rows, explained = [], set()
        for p in pred.stable_cycles:
            m = p.measure

            def amp_error(c, p=p, m=m):
                return c.amplitude_of(m) / p.amplitude - 1

            def period_error(c, p=p):
                return c.period / p.period - 1

            best = min(sustained, default=None, key=lambda c: (
                abs(period_error(c)) > AGREEMENT, abs(math.log(
                    max(c.amplitude_of(m), 1e-12) / p.amplitude))))
            row = {"kind": "cycle", "predicted": p, "simulated": best,
                   "amplitude_error": None, "period_error": None,
                   "agrees": False}
            if best is not None:
                row["amplitude_error"] = amp_error(best)
                row["period_error"] = period_error(best)
                row["agrees"] = bool(abs(row["amplitude_error"]) <= AGREEMENT
                                     and abs(row["period_error"]) <= AGREEMENT)
            for c in sustained:
                if (abs(amp_error(c)) <= AGREEMENT and
                        abs(period_error(c)) <= AGREEMENT):
                    explained.add(id(c))
            rows.append(row)
        if pred.grows:
            spinning = [c for c in sustained if c.passes_half_turn]
            explained.update(id(c) for c in spinning)
            rows.append({"kind": "growth", "predicted": None,
                         "simulated": spinning[0] if spinning else None,
                         "amplitude_error": None, "period_error": None,
                         "agrees": bool(spinning)})
        if not pred.stable_cycles and not pred.grows:
            rows.append({"kind": "settles", "predicted": None,
                         "simulated": sustained[0] if sustained else None,
                         "amplitude_error": None, "period_error": None,
                         "agrees": not sustained})
            explained.update(id(c) for c in sustained)
        for c in sustained:
            if id(c) not in explained:
                rows.append({"kind": "unpredicted", "predicted": None,
                             "simulated": c, "amplitude_error": None,
                             "period_error": None, "agrees": False})
        return rows

    @property
    def agrees(self):
        """True if every row of :meth:`comparison` agrees."""
        return all(r["agrees"] for r in self.comparison())

    def summary(self):
        """Text report: model, predicted, exact and simulated cycles."""
        nl, loop, pr = self.nonlinearity, self.loop, self.prediction
        deg = math.degrees
        what = ("sampled loop G" if pr.method == "sampled"
                else "continuous model H")
        lines = [f"{nl.name}; {loop.describe()}",
                 f"  {what}: phase crossover {pr.omega_180:.4g} rad/s "
                 f"(period {2 * math.pi / pr.omega_180:.4g} s = "
                 f"{2 * math.pi / pr.omega_180 / loop.h:.3g} samples), gain "
                 f"{pr.gain:.4g} s: a cycle needs N(A) = {1 / pr.gain:.4g} "
                 f"1/s; max N(A) = {pr.N.max():.4g} 1/s"]
        lines += _prediction_lines(pr, loop)
        if self.classical is not None:
            lines += [line.replace("  ", "  (for reference) ", 1)
                      for line in _prediction_lines(self.classical, loop)]
        for c in self.exact or []:
            lines.append(
                f"  exact period-2 orbit: {c.stability} (multiplier "
                f"{c.multiplier:.4g}), peak +-{c.peak:.4g} rad "
                f"({deg(c.peak):.3g} deg), continuous first harmonic "
                f"{c.amplitude:.4g} rad ({deg(c.amplitude):.3g} deg)")
        if self.exact is not None and not self.exact:
            lines.append("  exact period-2 orbit: none")
        for c in self.attractors:
            starts = ", ".join(f"{deg(p0):g}" for p0, _, s in self.simulations
                               if s is c or s.same_outcome(c))
            if c.kind == "equilibrium":
                lines.append(f"  simulated: settles at phi_e = "
                             f"{deg(c.mean):.3g} deg (from {starts} deg)")
            else:
                lines.append(
                    f"  simulated: {c.kind} cycle, samples' first harmonic "
                    f"{deg(c.sampled_amplitude):.4g} deg, continuous "
                    f"{deg(c.amplitude):.4g} deg, peak {deg(c.peak):.4g} deg"
                    f", period {c.period:.4g} s ({c.period / loop.h:.3g} "
                    f"samples"
                    + (f", repeats after {c.samples}" if c.samples and
                       abs(c.samples - c.period / loop.h) > 1e-6 else "")
                    + f") (from {starts} deg)")
        for r in self.comparison():
            if r["kind"] == "settles":
                lines.append("  check: no cycle predicted; "
                             + ("every simulation settles: agrees"
                                if r["agrees"] else
                                "a simulation sustains a cycle: DISAGREES"))
            elif r["kind"] == "growth":
                lines.append("  check: growth past 180 deg predicted; "
                             + ("a simulation passes 180 deg: agrees"
                                if r["agrees"] else
                                "no simulation passes 180 deg: DISAGREES"))
            elif r["kind"] == "unpredicted":
                c = r["simulated"]
                lines.append(f"  check: simulated cycle A = {c.amplitude:.4g}"
                             f" rad, period {c.period:.4g} s matches no "
                             "prediction: DISAGREES")
            elif r["simulated"] is None:
                lines.append("  check: predicted cycle not found in any "
                             "simulation: DISAGREES")
            else:
                lines.append(
                    f"  check: amplitude {100 * r['amplitude_error']:+.1f} %, "
                    f"period {100 * r['period_error']:+.1f} % -> "
                    + ("agrees (within 15 %)" if r["agrees"]
                       else "DISAGREES (beyond 15 %)"))
        return "\n".join(lines)


def analyse_heading_loop(map_or_name="zfl", h=0.05, D=0.6, delay=0, lag=0.0,
                         initial=None, n_samples=None, A=None, pade_order=6,
                         phi0=0.0, method="sampled", **map_options):
    """Describing-function prediction and simulation of one heading loop.

    Parameters
    ----------
    map_or_name : FuzzyMap, fuzzy controller or str, default "zfl"
    h : float, default 0.05
        Sample time, s.
    D : float, default 0.6
        Distance of the slice, m.
    delay, lag, pade_order
        See :func:`heading_loop`.
    initial : sequence of float, optional
        Initial heading errors, rad; default 1, 3.3, 10, 45, 90, 170 deg.
        Every predicted stable or neutral cycle adds one simulation
        started next to it (on its exact orbit, perturbed by 0.1 %, where
        one was found).
    n_samples : int, optional
        Length of each simulation (see :func:`simulate_heading_loop`).
    A : array_like, optional
        Amplitudes of the analysis, rad.
    phi0 : float, default 0
        Operating heading error, rad: the target's bearing then turns at
        ``omega(phi0)`` so that ``phi0`` is the equilibrium (a reference
        that needs a steady turn rate). The slice is then not odd; the
        sampled describing function still balances the fundamental (Z-FL
        mid-cell at h = 0.05 s: within 0.2 %), the classical one drops
        the bias term and misses it; the simulation is exact.
    method : {"sampled", "continuous"}, default "sampled"
        The prediction checked (:func:`predict_limit_cycles`); with
        ``"sampled"`` the classical one is computed too, for reference.
    **map_options
        For a map name (``omega_max``, ``p``, ...).

    Returns
    -------
    HeadingLoopAnalysis
    """
    nl = FuzzySlice(map_or_name, D, phi0=phi0, **map_options)
    loop = heading_loop(h, delay, lag, pade_order)
    pred = predict_limit_cycles(nl, loop, A=A, method=method)
    classical = (predict_limit_cycles(nl, loop, A=A, method="continuous")
                 if method == "sampled" else None)
    exact = (period_two_orbits(nl, h) if loop.delay == 0 and loop.lag == 0
             and phi0 == 0 else None)
    if initial is None:
        initial = [nl.phi0 + math.radians(a) for a in DEFAULT_INITIAL_DEG]
    starts = [(float(p0), None, 0.0) for p0 in initial]
    for c in pred.stable_cycles:
        starts.append(_start_near(c, nl, loop))
    sims = []
    for p0, queue, rate in starts:
        r = simulate_heading_loop(nl, loop, p0, n_samples=n_samples,
                                  initial_commands=queue, initial_rate=rate)
        sims.append((p0, r, r.cycle()))
    return HeadingLoopAnalysis(nl, loop, pred, exact, sims, classical)


def _start_near(cycle, nl, loop):
    """Initial state next to a predicted cycle: ``(phi, commands, rate)``."""
    o = cycle.orbit
    if o is None:
        peak = (cycle.peak if cycle.peak is not None else
                cycle.amplitude * (math.pi ** 2 / 8
                                   if cycle.measure == "continuous" else 1))
        return (nl.phi0 + min(peak, math.pi - 1e-3), None, 0.0)
    k = int(np.argmax(np.abs(o.samples)))
    d = loop.delay
    queue = ([float(o.commands[(k - d + i) % o.n_samples]) for i in range(d)]
             if d else None)
    rate = float(o.rates[k]) if o.rates is not None else 0.0
    return (nl.phi0 + float(o.samples[k]) * (1 + 1e-3), queue, rate)

def _prediction_lines(pr, loop):
    deg = math.degrees
    name = pr.source
    lines = []
    if not pr.cycles:
        lines.append(f"  {name}: no limit cycle predicted")
    if pr.grows:
        lines.append(f"  {name}: N(A) gain > 1 up to A = pi: large "
                     "oscillations grow past +-180 deg (the robot spins, or "
                     "cycles about the backward heading)")
    for c in pr.cycles:
        line = (f"  {name}" + (f" [{c.pattern}]" if c.pattern else "")
                + f": {c.stability} cycle, A = {c.amplitude:.4g} rad "
                f"({deg(c.amplitude):.4g} deg, {c.measure} first harmonic), "
                f"period {c.period:.4g} s ({c.period / loop.h:.3g} samples)")
        if c.orbit is not None:
            o = c.orbit
            line += (f"; exact orbit: first harmonic {deg(o.amplitude):.4g}"
                     f" deg, peak {deg(o.peak):.4g} deg, Floquet |mu| = "
                     f"{o.spectral_radius:.4g}"
                     + (f", repeats after {o.n_samples} samples (period "
                        "doubling)" if o.harmonic == 2 else ""))
        lines.append(line)
    return lines
