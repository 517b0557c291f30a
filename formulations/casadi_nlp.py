"""``casadi``: the tick as a NONLINEAR program on the exact kinematics, solved by IPOPT.

Instead of the assembled QP it solves, from the tick's :class:`~wbc_kick.control.tick.TickContext`,

    min_Δu  Σ_k w_k (p_toe(u')_k − p*_k)²                            toe (p* clipped to a step)
          + Σ_k w_o,k e_k(R* R_kick(u')ᵀ)²  + w_t ‖e(R*_t R_torso(u')ᵀ)‖²   foot, torso attitude
          + Σ_k w_c,k (c(u')_k − c*_k)²                                CoM (x, y, height)
          + Σ_i w_p,i (u'_i − ref_i)² + w_r ‖Δu‖²                       posture, regularisation
          + w_s ‖Δu − Δu_last‖²                                         step change (last tick's Δu)
          + w_L (J_L Δu / dt)²                                          yaw momentum (J_L at u)
          − w_f f_δ(p_toe(u'))                                          retraction only
    s.t.    max(l − u, −v dt) ≤ Δu ≤ min(h − u, v dt)                   joint and velocity limits
            A c_xy(u') ≤ b − margin                                      CoM in the shrunk polygon
            A (c_xy(u') + (c_xy(u') − c_xy(u)) / (ω dt)) ≤ b − margin_ξ   capture point (dynamic balance)
            p_toe,z(u') ≥ toe_height_min, p_toe(u') in the grid box       clearance, reachable space

with u' = u + Δu and every quantity from :mod:`wbc_kick.model.casadi_kinematics` (exact FK and CoM in
Σ_sup). e(E) = vee((E − Eᵀ)/2) = sin θ · n is the smooth attitude error (= log₃ to first order).
f_δ is eq 6 of the paper with ‖·‖ smoothed by ε² under the root. The solver is built once per
support foot with every per-tick number as a parameter, and warm-started from the last tick's
Δu (and multipliers).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.formulation import USABLE, TickSolution, checked_solution
from wbc_kick.control.limits import (
    COM_RECOVERY_STEP,
    INF,
    POLYGON_ROWS,
    capture_point_gain,
    joint_bounds,
    reachable_box_constraint,
)
from wbc_kick.control.qp import TickProblem
from wbc_kick.control.tick import TickContext, clipped_toe_target, toe_weights
from wbc_kick.errors import ConfigError
from wbc_kick.geometry import yaw_rotation
from wbc_kick.model.casadi_kinematics import CasadiKinematics

#: IPOPT return status → TickSolution status.
STATUS = {
    "Solve_Succeeded": "solved",
    "Solved_To_Acceptable_Level": "inaccurate",
    "Feasible_Point_Found": "inaccurate",
    "Maximum_Iterations_Exceeded": "max_iter",
    "Maximum_CpuTime_Exceeded": "max_iter",
    "Maximum_WallTime_Exceeded": "max_iter",
    "Infeasible_Problem_Detected": "infeasible",
    "Restoration_Failed": "infeasible",
    "Not_Enough_Degrees_Of_Freedom": "infeasible",
}
#: Smoothing of ‖p − p_f‖ in f_δ [m] (keeps its gradient finite at p = p_f).
FDELTA_EPS = 1e-4
#: Per-tick parameters, in the order they are stacked into p (name, size).
PARAMETERS: tuple[tuple[str, int], ...] = (
    ("u", 25), ("toe_target", 3), ("toe_weight", 3), ("foot_rotation", 9), ("foot_weight", 3),
    ("torso_rotation", 9), ("torso_weight", 1), ("com_target", 3), ("com_weight", 3),
    ("posture_reference", 25), ("posture_weight", 25), ("regularisation", 1), ("yaw_momentum_row", 25),
    ("yaw_momentum_weight", 1), ("last_step", 25), ("step_change", 1),
    ("polygon_A", 2 * POLYGON_ROWS), ("com_now", 2), ("capture_gain", 1), ("foot_target", 3), ("hit_direction", 3),
    ("delta", 1), ("fdelta_weight", 1),
)


@dataclass(frozen=True)
class CasadiSettings:
    """Settings of the IPOPT formulation.

    Attributes:
        max_iter: IPOPT iteration cap per tick.
        tol: IPOPT convergence tolerance (scaled KKT error).
        fdelta_weight: weight of −f_δ during retraction (small: the toe target already holds the
            f_δ ascent step) [-].
        warm_start: "primal" (x0 = last Δu) or "primal-dual" (also IPOPT's warm_start_init_point
            with the last multipliers).
        jit: compile the NLP's functions to C once (needs a C compiler); otherwise CasADi's VM.
    """

    max_iter: int = 20
    tol: float = 1e-6
    fdelta_weight: float = 0.01
    warm_start: str = "primal-dual"
    jit: bool = False

    def __post_init__(self) -> None:
        if not (isinstance(self.max_iter, int) and self.max_iter >= 1):
            raise ConfigError(f"casadi max_iter must be an integer ≥ 1, got {self.max_iter!r}")
        for name in ("tol",):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"casadi {name} must be a finite number > 0, got {value!r}")
        if not (math.isfinite(self.fdelta_weight) and self.fdelta_weight >= 0):
            raise ConfigError(f"casadi fdelta_weight must be a finite number ≥ 0, got {self.fdelta_weight!r}")
        if self.warm_start not in ("primal", "primal-dual"):
            raise ConfigError(f"casadi warm_start must be 'primal' or 'primal-dual', got {self.warm_start!r}")


def _attitude_error(target: ca.SX, rotation: ca.SX) -> ca.SX:
    """vee((E − Eᵀ)/2) with E = R* Rᵀ: sin θ · n, the rotation from R to R* in Σ_sup."""
    E = target @ rotation.T
    return 0.5 * ca.vertcat(E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1])


def f_delta_expression(p: ca.SX, p_f: ca.SX, v_h: ca.SX, delta: ca.SX) -> ca.SX:
    """f_δ(p) = (1 − δ)‖p − p_f‖ + δ (1 + (p_f − p)·v_h / ‖p_f − p‖) / 2 (eq 6), ‖·‖ smoothed."""
    d = p_f - p
    distance = ca.sqrt(ca.sumsqr(d) + FDELTA_EPS**2)
    return (1.0 - delta) * distance + delta * 0.5 * (1.0 + ca.dot(d, v_h) / distance)


class _Solver:
    """One IPOPT solver for one support foot, with the parameter layout of :data:`PARAMETERS`."""

    def __init__(self, kinematics: CasadiKinematics, support: str, settings: CasadiSettings) -> None:
        n = kinematics.n
        x = ca.SX.sym("du", n)
        p = ca.SX.sym("p", sum(size for _, size in PARAMETERS))
        par: dict[str, ca.SX] = {}
        start = 0
        for name, size in PARAMETERS:
            par[name] = p[start:start + size]
            start += size
        u_new = par["u"] + x
        r = kinematics.rooted(u_new, support)
        foot_R = ca.reshape(par["foot_rotation"], 3, 3)
        torso_R = ca.reshape(par["torso_rotation"], 3, 3)
        objective = (
            ca.dot(par["toe_weight"], (r.toe - par["toe_target"]) ** 2)
            + ca.dot(par["foot_weight"], _attitude_error(foot_R, r.kick_rotation) ** 2)
            + par["torso_weight"] * ca.sumsqr(_attitude_error(torso_R, r.torso_rotation))
            + ca.dot(par["com_weight"], (r.com - par["com_target"]) ** 2)
            + ca.dot(par["posture_weight"], (u_new - par["posture_reference"]) ** 2)
            + par["regularisation"] * ca.sumsqr(x)
            + par["step_change"] * ca.sumsqr(x - par["last_step"])
            + par["yaw_momentum_weight"] * ca.dot(par["yaw_momentum_row"], x) ** 2
            - par["fdelta_weight"] * f_delta_expression(r.toe, par["foot_target"], par["hit_direction"],
                                                        par["delta"]))
        polygon_A = ca.reshape(par["polygon_A"], POLYGON_ROWS, 2)
        capture = r.com[:2] + par["capture_gain"] * (r.com[:2] - par["com_now"])
        constraints = ca.vertcat(polygon_A @ r.com[:2], r.toe, polygon_A @ capture)
        options: dict[str, Any] = {
            "ipopt.print_level": 0, "print_time": 0, "ipopt.sb": "yes",
            "ipopt.max_iter": settings.max_iter, "ipopt.tol": settings.tol,
            "ipopt.acceptable_tol": 10 * settings.tol, "ipopt.acceptable_iter": 3,
            # The adaptive barrier update lets a warm-started tick finish in ~2 iterations
            # (monotone: ~6, measured on a recorded kick).
            "ipopt.mu_strategy": "adaptive",
        }
        if settings.warm_start == "primal-dual":
            options.update({"ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-6,
                            "ipopt.warm_start_mult_bound_push": 1e-6, "ipopt.mu_init": 1e-4})
        if settings.jit:
            options.update({"jit": True, "compiler": "shell", "jit_options": {"flags": ["-O2"]}})
        self.nlp = ca.nlpsol(f"wbc_kick_{support}", "ipopt", {"x": x, "p": p, "f": objective, "g": constraints},
                             options)
        self.n = n
        self.m = 2 * POLYGON_ROWS + 3


class CasadiNlpFormulation:
    """The tick's nonlinear program (exact kinematics, CoM and f_δ) through IPOPT."""

    name = "casadi"

    def __init__(self, **settings: object) -> None:
        self.settings = CasadiSettings(**settings)  # type: ignore[arg-type]
        self._kinematics: CasadiKinematics | None = None
        self._solvers: dict[str, _Solver] = {}
        self._x: FloatArray | None = None
        self._lam_x: FloatArray | None = None
        self._lam_g: FloatArray | None = None

    def reset(self) -> None:
        """Forget the warm start (the compiled solvers are kept: they do not depend on the kick)."""
        self._x = self._lam_x = self._lam_g = None

    def solver(self, support: str) -> _Solver:
        """The IPOPT solver rooted at ``support`` (built on first use)."""
        if support not in self._solvers:
            if self._kinematics is None:
                self._kinematics = CasadiKinematics()
            self._solvers[support] = _Solver(self._kinematics, support, self.settings)
        return self._solvers[support]

    def solve(self, problem: TickProblem) -> TickSolution:
        t0 = time.perf_counter()
        context = problem.context
        if not isinstance(context, TickContext):
            return checked_solution(problem, None, "error", 0.0, 0.0, None,
                                    "casadi needs problem.context (TickContext)")
        try:
            solver = self.solver(context.kinematics.support)
            args = self._arguments(context, solver)
            t1 = time.perf_counter()
            result = solver.nlp(**args)
            t2 = time.perf_counter()
            stats = solver.nlp.stats()
        except Exception as exc:  # an IPOPT/CasADi failure is a failed tick, not a crash
            self.reset()
            return checked_solution(problem, None, "error", time.perf_counter() - t0, 0.0, None, str(exc))
        return_status = str(stats.get("return_status", "unknown"))
        status = STATUS.get(return_status, "error")
        x = np.asarray(result["x"], dtype=float).ravel()
        count = stats.get("iter_count")
        iterations = None if count is None else int(count)
        if status in USABLE and np.all(np.isfinite(x)):
            self._x = x
            self._lam_x = np.asarray(result["lam_x"], dtype=float).ravel()
            self._lam_g = np.asarray(result["lam_g"], dtype=float).ravel()
        else:
            self.reset()
        return checked_solution(problem, x, status, t1 - t0, t2 - t1, iterations, return_status)

    # ------------------------------------------------------------------ per-tick numbers

    def _arguments(self, context: TickContext, solver: _Solver) -> dict[str, FloatArray]:
        """x0, p, bounds (and multipliers) of this tick."""
        tk = context.kinematics
        bounds = joint_bounds(tk.u, context.joint_lower, context.joint_upper, context.max_step)
        toe_lo, toe_hi = self._toe_bounds(context)
        polygon = context.polygon
        rows = min(len(polygon.A), POLYGON_ROWS)
        polygon_A = np.zeros((POLYGON_ROWS, 2))
        polygon_A[:rows] = polygon.A[:rows]
        polygon_hi = np.full(POLYGON_ROWS, INF)
        polygon_hi[:rows] = polygon.b[:rows] - context.com_margin
        omega, _ = capture_point_gain(tk, context.dt)
        capture_hi = np.full(POLYGON_ROWS, INF)
        capture_hi[:rows] = np.maximum(polygon.b[:rows] - context.capture_point_margin - polygon.A[:rows] @ tk.com[:2],
                                       -COM_RECOVERY_STEP) + polygon.A[:rows] @ tk.com[:2]
        values = {
            "u": tk.u, "toe_target": clipped_toe_target(context), "toe_weight": toe_weights(context),
            "foot_rotation": yaw_rotation(context.foot_yaw).ravel(order="F"),
            "foot_weight": np.array([context.weights.foot_tilt, context.weights.foot_tilt, context.weights.foot_yaw]),
            "torso_rotation": np.asarray(context.torso_target, dtype=float).ravel(order="F"),
            "torso_weight": np.array([context.weights.torso]),
            "com_target": context.com_target,
            "com_weight": np.array([context.weights.com, context.weights.com, context.weights.com_height]),
            "posture_reference": context.posture_reference, "posture_weight": context.posture_weights,
            "regularisation": np.array([context.weights.regularisation]),
            "yaw_momentum_row": tk.J_yaw_momentum[0] / context.dt,
            "yaw_momentum_weight": np.array([context.weights.yaw_momentum]),
            "last_step": context.last_step, "step_change": np.array([context.step_change]),
            "polygon_A": polygon_A.ravel(order="F"), "com_now": tk.com[:2],
            "capture_gain": np.array([1.0 / (omega * context.dt)]), **self._fdelta(context),
        }
        p = np.concatenate([np.asarray(values[name], dtype=float).ravel() for name, _ in PARAMETERS])
        x0 = np.zeros(solver.n) if self._x is None else np.clip(self._x, bounds.lower, bounds.upper)
        args: dict[str, FloatArray] = {
            "x0": x0, "p": p, "lbx": bounds.lower, "ubx": bounds.upper,
            "lbg": np.concatenate([np.full(POLYGON_ROWS, -INF), toe_lo, np.full(POLYGON_ROWS, -INF)]),
            "ubg": np.concatenate([polygon_hi, toe_hi, capture_hi]),
        }
        if self.settings.warm_start == "primal-dual" and self._lam_x is not None and self._lam_g is not None:
            args["lam_x0"] = self._lam_x
            args["lam_g0"] = self._lam_g
        return args

    def _fdelta(self, context: TickContext) -> dict[str, FloatArray]:
        """f_δ data; its weight is zero outside retraction or before a plan exists."""
        p_f, v_h = np.asarray(context.foot_target, dtype=float), np.asarray(context.hit_direction, dtype=float)
        active = bool(np.all(np.isfinite(context.retraction_point)) and np.all(np.isfinite(p_f))
                      and np.all(np.isfinite(v_h)) and np.linalg.norm(v_h) > 1e-9)
        if not active:  # harmless finite placeholders: the term is multiplied by 0
            p_f, v_h = np.array([1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
        return {"foot_target": p_f, "hit_direction": v_h / np.linalg.norm(v_h), "delta": np.array([context.delta]),
                "fdelta_weight": np.array([self.settings.fdelta_weight if active else 0.0])}

    @staticmethod
    def _toe_bounds(context: TickContext) -> tuple[FloatArray, FloatArray]:
        """Bounds of the toe position [m]: the reachable-grid box and the clearance height."""
        tk = context.kinematics
        box = reachable_box_constraint(tk, context.grid)
        lower = np.where(box.lower <= -INF, -INF, tk.toe + box.lower)
        upper = np.where(box.upper >= INF, INF, tk.toe + box.upper)
        lower[2] = max(lower[2], context.toe_height_min)
        upper[2] = max(upper[2], lower[2])
        return lower, upper


def create(**settings: object) -> CasadiNlpFormulation:
    """Registry factory."""
    return CasadiNlpFormulation(**settings)
