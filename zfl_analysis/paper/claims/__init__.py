"""Every claim of the paper's Secs. IV-C, IV-D and V, tested on our runs.

Each :class:`Claim` is a quote of the paper and a *reading*: a set of
comparisons, each between Z-FL and one rival (or between two
controllers) for one metric in one cell (grid, scenario, noise level).
A comparison *holds* or not by these rules:

- **noisy cells** (seeds 0..N-1, paired): "Z-FL better" holds when the
  Holm-adjusted two-sided Wilcoxon signed-rank p < 0.05 and Z-FL's mean is
  the lower (:mod:`zfl_analysis.statistics`);
- **noise-free cells** are deterministic (one run, no sampling variance,
  no test): "better" holds when Z-FL is lower by more than
  :data:`MARGIN` (5 %) of the rival's value;
- "**no significant difference**" holds when the two means differ by at
  most :data:`MARGIN` (an equivalence reading: a non-significant test over
  10 seeds is not evidence of equality);
- rankings ("the minimum", "smoothest") compare the means of the paper's
  four controllers; ties within 1e-9 count for Z-FL.

A claim about noise-free figures (Sec. IV-C, Sec. V) is tested noise-free
*and* at low noise (δ = 0.1 rad/s, the smallest perturbation we run),
which is where "significantly" can be given a p-value. The verdict over
the claim's comparisons, with q the share that hold: "all"-claims are
**reproduced** when every comparison holds, **mixed** when at least half
do, **not reproduced** otherwise; "most"/"overall" claims are reproduced
when more than half hold, mixed from a quarter to a half, not reproduced
below a quarter.

Only the paper's four controllers enter a verdict. NMPC, Kanayama and pure
pursuit (extras) are reported beside it.

Sec. V ran on a real Pioneer 3DX over a 1 s link. Our "real_robot" grid is
a kinematic stand-in (h = 1 s, start heading 0, omega_max = 6 rpm; see
:mod:`zfl_analysis.paper.reproduce`); the paper's Sec. V-A adds the noise to the
robot's velocities, we keep the wheel-speed noise of Sec. IV-D.

The work is split by job: :mod:`.context` (what the claims are judged
on), :mod:`.outcomes` (the comparisons), :mod:`.definitions` (the claims
as data, :data:`CLAIMS`), :mod:`.verdict` (:func:`evaluate`) and
:mod:`.report` (:func:`write_markdown`). The public names are importable
from ``zfl_analysis.paper.claims``.
"""
from .context import (MARGIN, PAPER_FOUR, PAPER_RIVALS, PAPER_SCENARIOS,
                      SUBJECT, TRANSIENT, Context)
from .definitions import CLAIMS, Claim
from .outcomes import Outcome
from .report import write_markdown
from .verdict import ClaimResult, evaluate

__all__ = ["MARGIN", "SUBJECT", "PAPER_FOUR", "PAPER_RIVALS",
           "PAPER_SCENARIOS", "TRANSIENT", "Claim", "ClaimResult", "Context", "CLAIMS",
           "Outcome", "evaluate", "write_markdown"]
