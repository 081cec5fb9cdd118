"""Every claim of the paper's Secs. IV-C, IV-D and V, tested on our runs.

Each :class:`Claim` is a quote of the paper and a *reading*: a set of
comparisons, each between Z-FL and one rival (or between two
controllers) for one metric in one cell (grid, scenario, noise level).
Each comparison is labelled by one rule (:mod:`.rule`): a difference is
*established* when it is at least :data:`MARGIN` (5 %) of the rival's mean
and, where there is noise, the Holm-adjusted two-sided Wilcoxon
signed-rank p < 0.05 (:mod:`zfl_analysis.statistics`). "Z-FL better"
holds when Z-FL is established lower; "no significant difference" when
no difference is established; rankings ("the minimum", "smoothest") when
the controller is established lower than each other one. Comparisons
equal by construction (both sides the error at t = 0, exact ties) are
*untestable*, those whose controllers do not track (path over ground
under half the reference's) *uninformative*; neither counts.

A claim about noise-free figures (Sec. IV-C, Sec. V) is tested noise-free
*and* at low noise (δ = 0.1 rad/s, the smallest perturbation we run),
which is where "significantly" can be given a p-value. The verdict over
the counted comparisons, with q the share that hold: "all"-claims are
**reproduced** when every comparison holds, **mixed** when at least half
do, **not reproduced** otherwise; "most"/"overall" claims are reproduced
when more than half hold, mixed from a quarter to a half, not reproduced
below a quarter; a claim none of whose comparisons counts is
**untestable** or **uninformative**.

Only the paper's four controllers enter a verdict. NMPC, Kanayama and pure
pursuit (extras) are reported beside it.

Sec. V ran on a real Pioneer 3DX over a 1 s link. Our "real_robot" grid is
a kinematic stand-in (h = 1 s, start heading 0, omega_max = 6 rpm; see
:mod:`zfl_analysis.paper.reproduce`); the paper's Sec. V-A adds the noise to the
robot's velocities, we keep the wheel-speed noise of Sec. IV-D.

The work is split by job: :mod:`.rule` (the one rule), :mod:`.context`
(what the claims are judged on), :mod:`.outcomes` (the comparisons), :mod:`.definitions` (the claims
as data, :data:`CLAIMS`), :mod:`.verdict` (:func:`evaluate`) and
:mod:`.report` (:func:`write_markdown`), :mod:`.robustness` (in how many
settings of the sensitivity sweep each verdict holds). The public names are importable
from ``zfl_analysis.paper.claims``.
"""
from .context import (MARGIN, PAPER_FOUR, PAPER_RIVALS, PAPER_SCENARIOS,
                      SUBJECT, TRANSIENT, Context)
from .definitions import CLAIMS, Claim
from .outcomes import Outcome
from .report import findings_lines, write_markdown
from .robustness import read_robustness, robustness_table
from .verdict import ClaimResult, evaluate

__all__ = ["MARGIN", "SUBJECT", "PAPER_FOUR", "PAPER_RIVALS",
           "PAPER_SCENARIOS", "TRANSIENT", "Claim", "ClaimResult", "Context", "CLAIMS",
           "Outcome", "evaluate", "write_markdown", "findings_lines",
           "read_robustness",
           "robustness_table"]
