"""The kick model: the ball's outgoing direction as a function of what the controller commands.

The foot does not send the ball exactly along the commanded hit direction v_h. The servos lag
the commanded toe (by 4–10 cm at 2 m/s), so a swing that starts off the hit line meets the ball
off-centre, and the toe–ball–floor contact adds a turn of its own. The kick model predicts, for
a swing about to start,

    e = θ_out − θ_c   [deg]

(θ_c the commanded direction of v_h, θ_out the ball's) from the swing's features, all known when
the execution starts (:func:`swing_features`, in Σ_sup; a right-foot kick is mirrored into the
left foot's frame, so one model serves both feet):

    θ_c [rad], the toe's lateral offset from the hit line [m] and its distance behind p_f along
    v_h [m], and p_f's x, y [m].

It is a smoothed thin-plate-spline regression (:class:`scipy.interpolate.RBFInterpolator`,
smoothing :data:`SMOOTHING`) of e on the standardised features of simulated kicks of a seeded
training set (``wbc-kick kickmodel fit``); its held-out residual on 591 kicks is 1.6° (median),
where a ridge regression on the degree-2 monomials left 2.6°. A linear model of the held-out
|residual| gives the predicted precision σ̂ [deg] of a kick. :func:`wbc_kick.reach.aim.aim_kick`
inverts the model: it commands the θ_c whose predicted θ_out is the requested direction.

The file (``models/nao/kick_model.json``) is versioned like the grids: it names the model hash it
was fitted on, the feet it serves and its format version, and loading refuses any other.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import RBFInterpolator

from wbc_kick.errors import KickModelError
from wbc_kick.model.files import model_hash, models_dir
from wbc_kick.model.stance import FEET
from wbc_kick.reach.request import KickGeometry

#: Format version of the kick model file (2: the thin-plate spline; 1 was a degree-2 ridge).
KICK_MODEL_VERSION = 2
#: The features, in order (units in the names).
FEATURES = ("direction_rad", "lateral_offset_m", "along_m", "target_x_m", "target_y_m")
#: Smoothing of the thin-plate spline (0 interpolates every kick; the kicks scatter by ~2°).
SMOOTHING = 1.0
#: Ridge weight of the linear σ̂ model.
RIDGE = 1.0
#: Folds of the cross-validation that gives the held-out residuals (the σ̂ model's data).
FOLDS = 10
#: Fewest kicks a model is fitted to.
MIN_KICKS = 21
#: Smallest precision σ̂ the model predicts [deg] (a fitted |residual| can go negative).
MIN_SPREAD_DEG = 0.1


def default_kick_model_file() -> Path:
    """The committed kick model of the NAO."""
    return models_dir() / "nao" / "kick_model.json"


def swing_features(toe: ArrayLike, geometry: KickGeometry, foot: str) -> NDArray[np.float64]:
    """The features (:data:`FEATURES`) of a swing from toe position ``toe`` [m, Σ_sup] towards
    ``geometry`` (p_f, v_h), kicked with ``foot``; a right-foot swing is mirrored (y → −y)."""
    if foot not in FEET:
        raise KickModelError(f"unknown foot {foot!r}; valid feet: {', '.join(FEET)}")
    side = 1.0 if foot == "left" else -1.0
    v_h = np.asarray(geometry.hit_direction, dtype=float)
    p_f = np.asarray(geometry.foot_target, dtype=float)
    normal = np.array([-v_h[1], v_h[0], 0.0])
    offset = np.asarray(toe, dtype=float) - p_f
    return np.array([side * math.atan2(v_h[1], v_h[0]), side * float(offset @ normal), -float(offset @ v_h),
                     float(p_f[0]), side * float(p_f[1])])


def _monomials(z: NDArray[np.float64], degree: int) -> NDArray[np.float64]:
    """All monomials of degree ≤ ``degree`` (1 or 2) of the rows of ``z`` (N, F) → (N, M)."""
    columns = [np.ones(len(z)), *z.T]
    if degree >= 2:
        columns += [z[:, i] * z[:, j] for i in range(z.shape[1]) for j in range(i, z.shape[1])]
    return np.column_stack(columns)


def _ridge(design: NDArray[np.float64], target: NDArray[np.float64], ridge: float) -> NDArray[np.float64]:
    penalty = ridge * np.eye(design.shape[1])
    penalty[0, 0] = 0.0  # the intercept is not shrunk
    return np.asarray(np.linalg.solve(design.T @ design + penalty, design.T @ target))


@dataclass(frozen=True, eq=False)
class KickModel:
    """A fitted kick model (see the module doc).

    Attributes:
        model_hash: hash of the NAO model it was fitted on.
        feet: the kicking feet it serves.
        mean, scale: the features' standardisation (training mean and standard deviation).
        centres: the training kicks' standardised features (N, F), the spline's centres.
        errors: their e [deg] (N,).
        smoothing: the spline's smoothing.
        spread_coefficients: coefficients of |residual| [deg] on the degree-1 monomials.
        feature_min, feature_max: the training set's range of each feature (the model's domain).
        training: how it was made (kicks, seed, residual figures, command).
    """

    model_hash: str
    feet: tuple[str, ...]
    mean: NDArray[np.float64]
    scale: NDArray[np.float64]
    centres: NDArray[np.float64]
    errors: NDArray[np.float64]
    smoothing: float
    spread_coefficients: NDArray[np.float64]
    feature_min: NDArray[np.float64]
    feature_max: NDArray[np.float64]
    training: Mapping[str, Any] = field(default_factory=dict)
    version: int = KICK_MODEL_VERSION

    def __post_init__(self) -> None:
        n = len(FEATURES)
        kicks = np.shape(self.errors)[0] if np.ndim(self.errors) == 1 else -1
        shapes = {"mean": (n,), "scale": (n,), "feature_min": (n,), "feature_max": (n,),
                  "spread_coefficients": (1 + n,), "errors": (kicks,), "centres": (kicks, n)}
        for name, shape in shapes.items():
            array = np.array(getattr(self, name), dtype=np.float64)
            if array.shape != shape or not np.all(np.isfinite(array)):
                raise KickModelError(f"kick model field {name} must be finite numbers of shape {shape}, "
                                     f"got shape {array.shape}")
            array.flags.writeable = False
            object.__setattr__(self, name, array)
        if kicks < MIN_KICKS:
            raise KickModelError(f"a kick model needs at least {MIN_KICKS} kicks, got {max(kicks, 0)}")
        if not (math.isfinite(self.smoothing) and self.smoothing >= 0.0):
            raise KickModelError(f"kick model smoothing must be ≥ 0, got {self.smoothing!r}")
        if np.any(self.scale <= 0.0):
            raise KickModelError("kick model scales must be > 0")
        if not self.feet or any(f not in FEET for f in self.feet):
            raise KickModelError(f"kick model feet must be some of {', '.join(FEET)}, got {self.feet!r}")
        object.__setattr__(self, "feet", tuple(self.feet))

    def _standard(self, features: ArrayLike) -> NDArray[np.float64]:
        return (np.atleast_2d(np.asarray(features, dtype=float)) - self.mean) / self.scale

    @functools.cached_property
    def _spline(self) -> RBFInterpolator:
        return RBFInterpolator(self.centres, self.errors, smoothing=self.smoothing, kernel="thin_plate_spline")

    def prepare(self) -> None:
        """Solve the spline's linear system now (about 10 ms for ~600 centres) instead of at the first
        prediction: a controller calls it when it is built, not in a control tick."""
        _ = self._spline

    def error_deg(self, features: ArrayLike) -> NDArray[np.float64]:
        """Predicted e = θ_out − θ_c [deg] in the mirrored (left-foot) frame; (F,) or (N, F) → (N,)."""
        return np.asarray(self._spline(self._standard(features)))

    def spread_deg(self, features: ArrayLike) -> NDArray[np.float64]:
        """Predicted precision σ̂ [deg]: the expected |θ_out − θ_out predicted|; (N,)."""
        return np.maximum(_monomials(self._standard(features), 1) @ self.spread_coefficients, MIN_SPREAD_DEG)

    def in_domain(self, features: ArrayLike) -> NDArray[np.bool_]:
        """Whether each feature row lies inside the training set's range (no extrapolation); (N,)."""
        rows = np.atleast_2d(np.asarray(features, dtype=float))
        return np.all((rows >= self.feature_min) & (rows <= self.feature_max), axis=1)

    @property
    def identity(self) -> dict[str, Any]:
        """What the result JSON says about the model (its file's content hash, size, version)."""
        digest = hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()[:12]
        return {"version": self.version, "id": digest, "kicks": self.training.get("kicks"),
                "residual_median_deg": self.training.get("residual_median_deg")}

    def to_dict(self) -> dict[str, Any]:
        return {"format": "wbc_kick kick model", "version": self.version, "model_hash": self.model_hash,
                "feet": list(self.feet), "features": list(FEATURES),
                **{name: [float(v) for v in getattr(self, name)] for name in
                   ("mean", "scale", "errors", "spread_coefficients", "feature_min", "feature_max")},
                "centres": [[round(float(v), 9) for v in row] for row in self.centres],
                "smoothing": self.smoothing,
                "training": dict(self.training)}

    def save(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_dict(), indent=1) + "\n")

    @classmethod
    def load(cls, path: Path, expected_model_hash: str | None = None, foot: str | None = None) -> KickModel:
        """Read a kick model file; :class:`KickModelError` for a missing, corrupt or foreign file
        (another format version, model hash or foot)."""
        try:
            data = json.loads(Path(path).read_text())
        except FileNotFoundError:
            raise KickModelError(f"no kick model at {path}; fit one with `wbc-kick kickmodel fit`") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise KickModelError(f"kick model {path} is not readable JSON: {exc}") from None
        if not isinstance(data, dict) or data.get("format") != "wbc_kick kick model":
            raise KickModelError(f"{path} is not a wbc_kick kick model file")
        if data.get("version") != KICK_MODEL_VERSION:
            raise KickModelError(f"kick model {path} has format version {data.get('version')!r}; this code reads "
                                 f"version {KICK_MODEL_VERSION}: refit it with `wbc-kick kickmodel fit`")
        if data.get("features") != list(FEATURES):
            raise KickModelError(f"kick model {path} has features {data.get('features')!r}, expected {list(FEATURES)}")
        expected = expected_model_hash if expected_model_hash is not None else model_hash()
        if data.get("model_hash") != expected:
            raise KickModelError(f"kick model {path} was fitted on model {data.get('model_hash')!r}, not on the "
                                 f"current model {expected!r}: refit it with `wbc-kick kickmodel fit`")
        feet = data.get("feet")
        if foot is not None and (not isinstance(feet, list) or foot not in feet):
            raise KickModelError(f"kick model {path} serves the feet {feet!r}, not the {foot!r} foot")
        try:
            return cls(model_hash=data["model_hash"], feet=tuple(feet or ()), mean=data["mean"], scale=data["scale"],
                       centres=data["centres"], errors=data["errors"], smoothing=float(data["smoothing"]),
                       spread_coefficients=data["spread_coefficients"],
                       feature_min=data["feature_min"], feature_max=data["feature_max"],
                       training=data.get("training", {}), version=data["version"])
        except (KeyError, TypeError, ValueError) as exc:
            raise KickModelError(f"kick model {path} is incomplete or malformed: {exc}") from None


def fit_kick_model(features: ArrayLike, errors_deg: ArrayLike, training: Mapping[str, Any] | None = None,
                   feet: tuple[str, ...] = FEET, smoothing: float = SMOOTHING,
                   hash_of_model: str | None = None) -> KickModel:
    """Fit the kick model to ``features`` (N, F) (:func:`swing_features`) and the measured
    e = θ_out − θ_c [deg] (N,) in the same mirrored frame. The residual figures added to
    ``training`` are held out (:data:`FOLDS`-fold cross-validation), and so are the residuals the
    σ̂ model is fitted to."""
    x = np.asarray(features, dtype=float)
    e = np.asarray(errors_deg, dtype=float)
    if x.ndim != 2 or x.shape[1] != len(FEATURES) or e.shape != (len(x),):
        raise KickModelError(f"features must be (N, {len(FEATURES)}) and errors (N,), got {x.shape} and {e.shape}")
    keep = np.all(np.isfinite(x), axis=1) & np.isfinite(e)
    x, e = x[keep], e[keep]
    if len(x) < MIN_KICKS:
        raise KickModelError(f"a kick model needs at least {MIN_KICKS} kicks with a measured direction, got {len(x)}")
    mean, scale = x.mean(axis=0), np.maximum(x.std(axis=0), 1e-9)
    z = (x - mean) / scale
    held_out = np.empty(len(z))
    folds = np.arange(len(z)) % FOLDS  # deterministic folds (the rows come in a seeded order)
    for fold in range(FOLDS):
        test = folds == fold
        spline = RBFInterpolator(z[~test], e[~test], smoothing=smoothing, kernel="thin_plate_spline")
        held_out[test] = e[test] - spline(z[test])
    spread = _ridge(_monomials(z, 1), np.abs(held_out), RIDGE)
    info = {**(training or {}), "kicks": len(x), "model": "thin-plate spline", "smoothing": smoothing,
            "error_median_deg": round(float(np.median(np.abs(e))), 3),
            "heldout_residual_median_deg": round(float(np.median(np.abs(held_out))), 3),
            "heldout_residual_p90_deg": round(float(np.percentile(np.abs(held_out), 90)), 3),
            "residual_median_deg": round(float(np.median(np.abs(held_out))), 3)}
    return KickModel(model_hash=hash_of_model if hash_of_model is not None else model_hash(), feet=feet, mean=mean,
                     scale=scale, centres=z, errors=e, smoothing=smoothing, spread_coefficients=spread,
                     feature_min=x.min(axis=0), feature_max=x.max(axis=0), training=info)


#: :attr:`KickSetup.kick_model` value meaning "the committed model, if there is one".
DEFAULT_KICK_MODEL = "default"


def resolve_kick_model(choice: str | Path | None, foot: str) -> KickModel | None:
    """The kick model a set-up asks for: None (no model), :data:`DEFAULT_KICK_MODEL` (the committed
    file, None when there is none) or a file path (which must load). A file for another model
    hash, foot or version raises :class:`KickModelError`."""
    if choice is None:
        return None
    if isinstance(choice, str) and choice == DEFAULT_KICK_MODEL:
        path = default_kick_model_file()
        return KickModel.load(path, foot=foot) if path.is_file() else None
    return KickModel.load(Path(choice), foot=foot)
