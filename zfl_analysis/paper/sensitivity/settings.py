"""What the paper leaves open, as named settings of the grids.

A :class:`Setting` changes controller options (for every controller whose
factory takes them: the spec says so, never a name match) and, for the
Sec. IV grid only, run keywords (the sample time; the Sec. V stand-in
keeps its 1 s link), or run keywords of both grids (the plant).
:data:`SETTINGS` is the default sweep.
"""
from dataclasses import dataclass

from ...systems.controllers import controller_spec
from ..catalog import paper_controllers

__all__ = ["Setting", "SETTINGS", "setting", "tuned_setting",
           "default_settings"]


@dataclass(frozen=True)
class Setting:
    """One variation of the unpublished choices.

    Attributes
    ----------
    name : str
        Short label (a column of the verdict map).
    group : str
        What it varies (``"default"``, ``"phi_e cores"``, ...).
    options : tuple of (str, object)
        Controller options; each applies to the controllers that take it.
    run : tuple of (str, object)
        ``zfl.run`` keywords of the Sec. IV grid (e.g. ``("h", 0.1)``).
    run_both : tuple of (str, object)
        ``zfl.run`` keywords of both grids (e.g. ``("plant", "p3dx")``).
    note : str
        A caveat printed under the sweep's table (empty: none).
    per_controller : tuple of (str, tuple of (str, object))
        Options of named controllers (e.g. each one's tuned parameters),
        applied after `options`.
    """

    name: str
    group: str
    options: tuple = ()
    run: tuple = ()
    run_both: tuple = ()
    note: str = ""
    per_controller: tuple = ()

    def options_for(self, controller, config):
        """The options of `controller` in grid `config` under this setting."""
        spec = controller_spec(controller)
        opts = {k: v for k, v in self.options if spec.takes(k)}
        opts.update(dict(dict(self.per_controller).get(controller, ())))
        if config == "sim":
            opts.update(dict(self.run))
        opts.update(dict(self.run_both))
        return opts


#: The default sweep [choice, docs/method.md §17]: the shipped defaults,
#: then one change at a time.
SETTINGS = (
    Setting("default", "default"),
    Setting("phi_e warp 0.8", "phi_e cores", (("core_warp", {"phi_e": 0.8}),)),
    Setting("phi_e warp 1.25", "phi_e cores", (("core_warp", {"phi_e": 1.25}),)),
    Setting("D warp 0.8", "D cores", (("core_warp", {"D": 0.8}),)),
    Setting("D warp 1.25", "D cores", (("core_warp", {"D": 1.25}),)),
    Setting("p = 2", "p", (("p", 2.0),)),
    Setting("p = 8", "p", (("p", 8.0),)),
    Setting("Z-FL KH", "interpolation", (("interpolation", "kh"),)),
    Setting("omega_max 8", "omega_max", (("omega_max", 8.0),)),
    Setting("omega_max 4", "omega_max", (("omega_max", 4.0),)),
    Setting("h = 0.1 s", "h", run=(("h", 0.1),)),
    Setting("p3dx plant", "plant", run_both=(("plant", "p3dx"),),
            note="the MuJoCo Pioneer 3DX at the paper's start poses. Its "
                 "noise-free cells are single runs of loops that are "
                 "ill-conditioned on this plant (a last-bit change of the "
                 "start grows; docs/method.md), so its noise-free "
                 "comparisons are weaker evidence than the noisy ones; the "
                 "p3dx experiments (`zfl-analysis reproduce --plant p3dx`) "
                 "give those cells as distributions over start poses."),
)


def tuned_setting(controllers=None, folder=None):
    """The "tuned" setting: each controller with its parameters tuned on
    all five scenarios under the study's one budget
    (:func:`zfl_analysis.paper.tuned.tuned_options`, fold ``"all"``).

    Parameters
    ----------
    controllers : sequence of str, optional
        Default the paper's four (:func:`~..catalog.paper_controllers`).
    folder : path, optional
        The tuned study's folder (default the committed
        ``paper_figures/tuned``).

    Returns
    -------
    Setting or None
        None when the study's parameters do not exist (not run yet).

    Raises
    ------
    ValueError
        When the file lacks a controller (naming it and the file).
    """
    from ..tuned import tuned_options
    if controllers is None:
        controllers = paper_controllers()
    try:
        per = tuple((c, tuple(sorted(tuned_options(c, folder=folder)
                                     .items())))
                    for c in controllers)
    except FileNotFoundError:
        return None
    return Setting("tuned", "tuning", per_controller=per,
                   note="each fuzzy controller with the parameters the "
                        "tuned study (`tuned/`) found on all five scenarios "
                        "(kinematic, h = 0.05 s, one budget of closed-loop "
                        "runs each), applied to both grids: at h = 1 s "
                        "they are not retuned.")


def default_settings(folder=None):
    """:data:`SETTINGS`, then :func:`tuned_setting` when the tuned study's
    parameters exist."""
    tuned = tuned_setting(folder=folder)
    return SETTINGS + ((tuned,) if tuned is not None else ())


def setting(name):
    """The setting of :func:`default_settings` called `name` (ValueError
    listing the known ones)."""
    for s in default_settings():
        if s.name == name:
            return s
    raise ValueError(f"unknown setting {name!r}; known: "
                     + ", ".join(repr(s.name) for s in default_settings()))
