"""The keys of ``diffusionAggregateDict``: one typed settings object, its defaults and meanings.

:class:`AggregateSettings` is the one place the Python side knows the dictionary: every key the
``diffusionAggregate`` utility (and ``diffusionDPMFoam``, from ``constant/``) reads, its default
and what it means. :func:`diffagg.write_aggregate_dict` writes through it, so a misspelled key
is refused before anything is written; ``diffagg init`` writes it in full, commented.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar

from ._exceptions import ConfigError
from ._foamio import Entry, format_entries

__all__ = ["COEFFS", "COMMAND_LINE", "DEFAULT_SOLVER", "AggregateSettings", "nearest_key"]

#: keys of each model's ``<model>Coeffs`` sub-dictionary, their defaults and meanings
COEFFS: dict[str, dict[str, tuple[Entry, str]]] = {
    "auto": {
        "tolerance": (1e-3, "accuracy asked of the explicit integrators"),
        "measureAbove": (
            48,
            "chebyshev without measuring up to this many products; above, the cheaper of chebyshev and richardson, measured",
        ),
        "costRatio": (
            0.5,
            "measured: richardson when its cost is below this share of chebyshev's (it is less accurate at N = 6)",
        ),
        "maxStages": (100000, "richardson without measuring above this many chebyshev products"),
    },
    "chebyshev": {
        "tolerance": (1e-3, "relative accuracy of the polynomial"),
        "maxStages": (100000, "most stages"),
        "limit": (True, "clip undershoots (positivity)"),
        "stencil": ("auto", "auto | fvMatrix | lattice"),
    },
    "richardson": {
        "nSteps": (6, "implicit steps of the coarse solve (even)"),
        "limit": (True, "clip undershoots (positivity)"),
    },
    "implicitEuler": {"nSteps": (8, "implicit Euler steps to tau = 1")},
    "crankNicolson": {"nSteps": (8, "Crank-Nicolson steps to tau = 1")},
    "explicitEuler": {
        "nSteps": (0, "steps (0: as many as the stability limit needs)"),
        "maxSteps": (100000, "most steps"),
        "stabilityLimit": ("subStep", "subStep | error"),
    },
    "none": {},
    "centroid": {},
    "firstMoment": {"nIter": (5, "iterations of the moment-preserving split")},
    "gaussianKernel": {
        "cutOff": (3.0, "kernel radius in bandwidths"),
        "normalise": (True, "each particle's weights sum to its volume"),
        "bandwidth": (None, "kernel bandwidth (default: the dictionary's bandwidth)"),
    },
}

#: the utility's linear solver when ``solver`` is not given
DEFAULT_SOLVER: dict[str, Entry] = {
    "solver": "PCG",
    "preconditioner": "DIC",
    "tolerance": 1e-12,
    "relTol": 0,
    "maxIter": 1000,
}

_SMOOTHING = (
    "auto",
    "chebyshev",
    "richardson",
    "implicitEuler",
    "crankNicolson",
    "explicitEuler",
    "none",
)
_SEEDING = ("centroid", "firstMoment", "gaussianKernel")


#: what each key of the dictionary means (the text ``diffagg init`` writes above it)
MEANINGS: dict[str, str] = {
    "cloud": "cloud name: <time>/lagrangian/<cloud>/",
    "cloudFormat": "auto | x (diffagg's x, d, U, f files) | openfoam (a solver's cloud: host cells, nParticle); auto: x if there is one, else openfoam",
    "outputs": "fields to write, any of (alpha U F); default alpha, and U, F when the cloud has U, f",
    "outsideParticles": "error | drop: a particle outside the mesh is an error, or left out",
    "cellSearch": "auto (lattice arithmetic on box meshes, else octree) | octree",
    "bandwidth": "smoothing bandwidth b: times d_p (relative) or in m (absolute); b = 6 d_p is the recommended value for resolved beds",
    "bandwidthMode": "relative | absolute",
    "diameter": "mean | max: the d_p of the relative mode",
    "perCellBandwidth": "relative mode: the diffusivity of each cell from its own particles' d_p",
    "alphaMin": "U.<cloud> is defined where alpha > alphaMin (zero elsewhere)",
    "packingLimit": "reported: the volume of cells with alpha above it",
    "seeding": "centroid (PCM: each particle to its cell) | firstMoment | gaussianKernel",
    "smoothing": "auto | chebyshev | richardson | implicitEuler | crankNicolson | explicitEuler | none",
    "laplacian": "the diffusion operator, 'Gauss <interpolation> <snGrad>'",
    "log": "print the smoothing's progress",
    "reuseMatrix": "keep the diffusion matrix between fields and steps",
    "solver": "linear solver of the implicit models (OpenFOAM's keys; auto's fallback: PCG/DIC, tolerance 1e-14)",
    "interpolation": "sample carrier fields at the particles: { fields (...); scheme cell; smooth true; } (diffusionAggregate); { fields (U); smooth true; velocity weighted; } (diffusionDPMFoam)",
    "coeffs": "per model: its <model>Coeffs sub-dictionary",
}


#: the keys ``diffagg init`` and ``diffagg run`` take on the command line (``--<key>``), with
#: their argparse settings
COMMAND_LINE: dict[str, dict[str, Any]] = {
    "bandwidth": {"type": float, "help": "b (default 6)"},
    "bandwidthMode": {
        "choices": ["relative", "absolute"],
        "help": "b in d_p (relative, default) or m",
    },
    "smoothing": {"help": "smoothing model (default auto)"},
    "seeding": {"help": "seeding model (default firstMoment)"},
}

#: the plain configuration: PCM seeding and implicit Euler (4 steps) with a tight PCG/DIC,
#: b = 3 d_p -- the one whose exact properties (adjointness, equality with laplacianFoam,
#: conservation to round-off) the tests and the stress cases pin
_PLAIN: dict[str, Entry] = {
    "cloud": "particles",
    "seeding": "centroid",
    "bandwidth": 3,
    "smoothing": "implicitEuler",
    "implicitEulerCoeffs": {"nSteps": 4},
    "solver": {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-13, "relTol": 0},
}

_BANDWIDTH_MODES = ("relative", "absolute")


def nearest_key(key: str, valid: Any) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``valid`` to ``key``, or an empty string."""
    close = difflib.get_close_matches(key, list(valid), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


@dataclass
class AggregateSettings:
    """The settings of ``diffusionAggregateDict``; ``None`` means the utility's default.

    Each attribute is a key of the dictionary (OpenFOAM's spelling); its meaning and default
    are in :data:`MEANINGS` and ``DEFAULTS``. ``coeffs`` maps a model (``implicitEuler``, ``chebyshev`` ...) to
    the entries of its ``<model>Coeffs``.
    """

    cloud: str | None = None
    cloudFormat: str | None = None
    outputs: list[str] | None = None
    outsideParticles: str | None = None
    cellSearch: str | None = None
    bandwidth: float | None = None
    bandwidthMode: str | None = None
    diameter: str | None = None
    perCellBandwidth: bool | None = None
    alphaMin: float | None = None
    packingLimit: float | None = None
    seeding: str | None = None
    smoothing: str | None = None
    laplacian: str | None = None
    log: bool | None = None
    reuseMatrix: bool | None = None
    solver: dict[str, Entry] | None = None
    coeffs: dict[str, dict[str, Entry]] = field(default_factory=dict)
    interpolation: dict[str, Entry] | None = None

    #: the utility's defaults (what :meth:`full` fills in)
    DEFAULTS: ClassVar[dict[str, Entry]] = {
        "cloud": "particles",
        "cloudFormat": "auto",
        "outsideParticles": "error",
        "cellSearch": "auto",
        "bandwidth": 6.0,
        "bandwidthMode": "relative",
        "diameter": "mean",
        "perCellBandwidth": False,
        "alphaMin": 1e-12,
        "packingLimit": 0.64,
        "seeding": "firstMoment",
        "smoothing": "auto",
        "laplacian": "Gauss linear uncorrected",
        "log": True,
        "reuseMatrix": True,
    }

    # ------------------------------------------------------------------------------ building
    @classmethod
    def key_names(cls) -> list[str]:
        """The dictionary's top-level keys (``<model>Coeffs`` for every model)."""
        names = [f.name for f in fields(cls) if f.name != "coeffs"]
        return names + [f"{model}Coeffs" for model in COEFFS]

    @classmethod
    def from_entries(cls, entries: Mapping[str, Entry], where: str = "") -> AggregateSettings:
        """Settings from dictionary entries (``implicitEulerCoeffs={...}`` etc. go to ``coeffs``).

        Raises
        ------
        ConfigError
            If a key (or a ``<model>Coeffs`` key) is unknown: the message lists the valid ones
            and the nearest.
        """
        prefix = f"{where}: " if where else ""
        own = {f.name for f in fields(cls)} - {"coeffs"}
        settings = cls()
        for key, value in entries.items():
            if value is None and (key in own or key.endswith("Coeffs")):
                continue  # None: not written (the utility's default)
            if key in own:
                if key == "laplacian" and isinstance(value, str):
                    value = value.strip('"')
                setattr(settings, key, value)
            elif key.endswith("Coeffs") and key[: -len("Coeffs")] in COEFFS:
                model = key[: -len("Coeffs")]
                sub = dict(value) if isinstance(value, Mapping) else None
                if sub is None:
                    raise ConfigError(f"{prefix}{key} must be a sub-dictionary, not {value!r}")
                for name in sub:
                    if name not in COEFFS[model]:
                        raise ConfigError(
                            f"{prefix}unknown key {name!r} in {key}"
                            f"{nearest_key(name, COEFFS[model])}; valid keys: "
                            f"{' '.join(COEFFS[model]) or '(none)'}"
                        )
                settings.coeffs[model] = sub
            else:
                raise ConfigError(
                    f"{prefix}unknown key {key!r} in diffusionAggregateDict"
                    f"{nearest_key(key, cls.key_names())}; valid keys: {' '.join(cls.key_names())}"
                )
        return settings

    @classmethod
    def plain(cls, absolute: float | None = None, **entries: Entry) -> AggregateSettings:
        """The plain configuration (PCM seeding, implicit Euler in 4 steps, PCG/DIC to 1e-13,
        b = 3 d_p) with ``entries`` on top, the bandwidth ``absolute`` metres if given: what
        the tests and the stress cases pin."""
        settings = cls.from_entries({**_PLAIN, **entries})
        return settings if absolute is None else settings.with_bandwidth(absolute, "absolute")

    def with_bandwidth(
        self, bandwidth: float, mode: str = "relative", diameter: str | None = None
    ) -> AggregateSettings:
        """A copy with the bandwidth ``bandwidth`` in particle diameters (``relative``; of the
        ``diameter`` rule, mean or max) or in metres (``absolute``)."""
        if mode not in _BANDWIDTH_MODES:
            raise ConfigError(f"bandwidth mode {mode!r}: one of {' '.join(_BANDWIDTH_MODES)}")
        out = self.replace(bandwidth=bandwidth, bandwidthMode=mode)
        if diameter is not None:
            out.diameter = diameter
        return out

    def bandwidth_text(self) -> str:
        """``6 d_p relative`` or ``0.003 m absolute`` (unset: the defaults)."""
        b = self.bandwidth if self.bandwidth is not None else self.DEFAULTS["bandwidth"]
        mode = self.bandwidthMode or self.DEFAULTS["bandwidthMode"]
        return f"{b:g} {'m' if mode == 'absolute' else 'd_p'} {mode}"

    def replace(self, **entries: Entry) -> AggregateSettings:
        """A copy with the given keys set (``<model>Coeffs=`` too; ``None`` removes a key),
        checked as :meth:`from_entries` checks them."""
        return AggregateSettings.from_entries({**self.entries(), **entries})

    def full(self) -> AggregateSettings:
        """A copy with every unset key at the utility's default (``outputs`` stays automatic)."""
        out = AggregateSettings(**{f.name: getattr(self, f.name) for f in fields(self)})
        for key, value in self.DEFAULTS.items():
            if getattr(out, key) is None:
                setattr(out, key, value)
        if out.solver is None and out.smoothing != "auto":  # auto's fallback: its own 1e-14
            out.solver = dict(DEFAULT_SOLVER)
        out.coeffs = dict(out.coeffs)
        for model in (out.seeding, out.smoothing):
            if model not in COEFFS:
                continue
            given = out.coeffs.get(model, {})
            defaults = {k: v for k, (v, _) in COEFFS[model].items() if v is not None}
            if defaults or given:
                out.coeffs[model] = {**defaults, **given}
        return out

    # ------------------------------------------------------------------------------ writing
    def entries(self) -> dict[str, Entry]:
        """The set keys as dictionary entries, in the dictionary's order."""
        out: dict[str, Entry] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "coeffs":
                for model, sub in value.items():
                    out[f"{model}Coeffs"] = sub
            elif value is not None:
                out[f.name] = f'"{value}"' if f.name == "laplacian" else value
        return out

    def text(self, comments: bool = False) -> str:
        """The dictionary's body; with ``comments``, each key's meaning above it."""
        entries = self.entries()
        if not comments:
            return format_entries(entries)
        meaning = MEANINGS
        intro = (
            "// Keys of diffusionAggregate (system/) and diffusionDPMFoam (constant/); every "
            "key is\n// optional but bandwidth. A key neither reads is an error.\n"
        )
        blocks = [intro]
        for key, value in entries.items():
            if key.endswith("Coeffs") and key not in meaning:
                model = key[: -len("Coeffs")]
                notes = "; ".join(f"{k}: {m}" for k, (_, m) in COEFFS[model].items())
                head = f"// {key}: coefficients of {model} ({notes})"
            else:
                default = self.DEFAULTS.get(key)
                suffix = "" if default is None else f" [default {_show(default)}]"
                head = f"// {key}: {meaning[key]}{suffix}"
            blocks.append(_wrap(head) + "\n" + format_entries({key: value}))
        for key in ("outputs", "solver", "interpolation"):
            if key not in entries:
                blocks.append(_wrap(f"// {key}: {meaning[key]}") + f"\n// {key} ...;\n")
        return "\n".join(blocks)


def _wrap(comment: str) -> str:
    """A ``//`` comment wrapped at 95 characters."""
    import textwrap

    return "\n".join(textwrap.wrap(comment, 95, subsequent_indent="//     "))


def _show(value: Entry) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)
