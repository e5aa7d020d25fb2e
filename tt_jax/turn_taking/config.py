"""Every number of the turn-taking model, in one frozen dataclass tree.

Defaults are the paper's settings where it gives them (Iizuka & Ikegami 2004, sections 2-4) and a documented
choice where it does not; `docs/model.md` keeps the table (symbol, value, what the paper says, why).
A run saves its `Config` as JSON beside its archive, and `Config.from_json` refuses anything it does not know,
so a config file can never silently mean something other than what it says.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from tt_jax.config import ConfigError, GAParams, Sections, validate_ga


@dataclass(frozen=True)
class VehicleParams:
    """Paper eqs. (1)-(2): M v' + D1 v + f1 + f2 = 0 and I theta'' + D2 theta' + tau(f1, f2) = 0."""

    radius: float = 5.0  # R, body radius; also the torque arm: tau = R (f1 - f2)
    mass: float = 1.0  # M
    inertia: float = 12.5  # I = M R^2 / 2, a uniform disc
    drag_linear: float = 1.0  # D1
    drag_angular: float = 50.0  # D2
    dt: float = 0.01  # Delta T_1, the Runge-Kutta step
    substeps: int = 100  # Delta T_2 = substeps * Delta T_1, one neural (game) step
    force_max: float = 5.0  # motor output z in (0, 1) maps to f = force_max (2 z - 1)
    unroll: int = 10  # Runge-Kutta sub-steps per loop iteration: speed only, results are unchanged
    integrator: str = "exact"  # "exact" (closed form of eqs. 1-2, vehicle.exact_advance) or "rk4" (the paper's)
    exact_intervals: int = 1  # the exact integrator's Gauss-Legendre sub-intervals per neural step
    exact_nodes: int = 7  # and nodes per sub-interval (1 x 7 agrees with RK4 to 6e-7 relative, docs/model.md)


@dataclass(frozen=True)
class NetworkParams:
    """Paper eqs. (3)-(6); the input and output sizes (I=3, K=5) are fixed by the sensors and motors."""

    hidden: int = 10  # J
    context: int = 3  # L
    context_init: float = 0.5  # c_l(-1): the sigmoid's midpoint, so no unit starts saturated
    distance_scale: float = 100.0  # d0 in the distance input y_2 = d / (d + d0)
    bearing_wrap: str = "behind"  # where y_1 jumps between 0 and 1: "behind" (the partner straight behind) or "right"
    init_scale: float = 1.0  # initial weights ~ N(0, init_scale^2)


@dataclass(frozen=True)
class GameParams:
    """The turn-taking game: rear scope, start placement, episode lengths and sensor noise."""

    rear_scope_r: float = 100.0  # r: how far behind the partner the rear scope reaches (docs/calibration.md)
    rear_scope_phi: float = math.pi / 4  # phi: half-angle of the rear scope about the partner's back
    require_facing: bool = True  # the agent having its turn must face its partner (makes turns exclusive)
    start_a: tuple[float, float] = (550.0, 300.0)
    start_b: tuple[float, float] = (650.0, 300.0)
    heading_a: float = math.pi / 2
    heading_b: float = math.pi / 2
    episode_lengths: tuple[int, ...] = (500, 1000, 1500)  # T
    sensor_noise: float = 0.1  # uniform noise amplitude on each input neuron during evolution
    min_turn_hold: int = 5  # steps a turn must be held before it counts as a role switch


@dataclass(frozen=True)
class FitnessParams:
    """Paper eqs. (7)-(11)."""

    s1: float = 1.0  # weight of F_turn
    s2: float = 0.1  # weight of F_predict (docs/calibration.md: 1.0 lets prediction crowd out turn-taking)
    normalize_per_length: bool = True  # divide F_turn by (T/2)^2 and F_predict by T^2 so each T weighs equally
    predict_form: str = "product"  # F_predict: -sum P_a x sum P_b (eq. 10, "product"), -(sum P_a + sum P_b) ("sum")
    # or rho_a x rho_b, rho = sum Q / (sum P + sum Q) against the persistence forecast's error Q ("skill"),
    # or -(log(mean P_a + floor) + log(mean P_b + floor)) / 2 ("log", the log of eq. 10 per step),
    # or (log((mean Q_a + floor) / (mean P_a + floor)) + the same for b) / 2 ("log_skill")
    s2_schedule: str = "constant"  # optax schedule of s2 over generations: "constant" or "linear" (staged weights)
    s2_end: float = 0.1  # the linear schedule's end value of s2
    s2_schedule_begin: int = 0  # generation at which the linear schedule starts to move s2 (turn-taking first)
    s2_schedule_steps: int = 1000  # generations over which it moves from s2 to s2_end
    predict_floor: float = 1e-4  # floor of the log forms: what a perfect predictor earns is bounded (-log 1e-4 = 9.2)
    stage_form: str = "none"  # F_predict's form from generation stage_begin on ("none": predict_form throughout);
    # e.g. the paper's product until turn-taking is established, then "skill" (a staged fitness, docs/model.md)
    stage_begin: int = 0  # generation from which stage_form replaces predict_form


PREDICT_FORMS = ("product", "sum", "skill", "log", "log_skill")


@dataclass(frozen=True)
class Config(Sections):
    """The turn-taking task's config (tt_jax.turn_taking.task, registered in tt_jax.tasks)."""

    vehicle: VehicleParams = field(default_factory=VehicleParams)
    network: NetworkParams = field(default_factory=NetworkParams)
    game: GameParams = field(default_factory=GameParams)
    fitness: FitnessParams = field(default_factory=FitnessParams)
    ga: GAParams = field(default_factory=GAParams)

    @classmethod
    def validate(cls, config) -> None:
        validate(config)


def validate(config: Config) -> None:
    """Raise ConfigError for a config the model cannot run."""
    v, n, g, f, ga = config.vehicle, config.network, config.game, config.fitness, config.ga

    def need(ok: bool, message: str):
        if not ok:
            raise ConfigError(message)

    for name, value in (("vehicle", v), ("network", n), ("game", g), ("fitness", f), ("ga", ga)):
        for key, field_value in dataclasses.asdict(value).items():
            for x in field_value if isinstance(field_value, tuple) else (field_value,):
                if isinstance(x, float):
                    need(math.isfinite(x), f"{name}.{key} must be finite, got {x}")
    # Zero drag would let speed grow without bound under a constant force.
    for name in ("radius", "mass", "inertia", "drag_linear", "drag_angular", "dt", "force_max"):
        need(getattr(v, name) > 0, f"vehicle.{name} must be > 0, got {getattr(v, name)}")
    need(v.substeps >= 1, f"vehicle.substeps must be >= 1, got {v.substeps}")
    need(1 <= v.unroll <= 25, f"vehicle.unroll must be between 1 and 25, got {v.unroll}")
    top_turn_per_step = v.dt * 2 * v.radius * v.force_max / v.drag_angular
    need(top_turn_per_step <= 0.5, f"vehicle.dt is too coarse for the top turn rate ({top_turn_per_step:.2f} rad per "
         "Runge-Kutta step, at most 0.5): lower dt or force_max, or raise drag_angular")
    need(v.integrator in ("rk4", "exact"), f"vehicle.integrator must be 'rk4' or 'exact', got {v.integrator!r}")
    need(v.exact_intervals >= 1 and v.exact_nodes >= 1, "vehicle.exact_intervals and exact_nodes must be >= 1")
    need(n.hidden >= 1, f"network.hidden must be >= 1, got {n.hidden}")
    need(n.context >= 0, f"network.context must be >= 0, got {n.context}")
    need(n.distance_scale > 0, f"network.distance_scale must be > 0, got {n.distance_scale}")
    need(n.init_scale >= 0, f"network.init_scale must be >= 0, got {n.init_scale}")
    need(
        n.bearing_wrap in ("behind", "right"),
        f"network.bearing_wrap must be 'behind' or 'right', got {n.bearing_wrap!r}",
    )
    need(f.predict_form in PREDICT_FORMS,
         f"fitness.predict_form must be one of {', '.join(PREDICT_FORMS)}, got {f.predict_form!r}")
    need(f.stage_form == "none" or f.stage_form in PREDICT_FORMS,
         f"fitness.stage_form must be 'none' or one of {', '.join(PREDICT_FORMS)}, got {f.stage_form!r}")
    need(f.stage_begin >= 0, f"fitness.stage_begin must be >= 0, got {f.stage_begin}")
    need(f.predict_floor > 0, f"fitness.predict_floor must be > 0 (the log forms need it), got {f.predict_floor}")
    need(g.rear_scope_r > 0, f"game.rear_scope_r must be > 0, got {g.rear_scope_r}")
    need(
        0 < g.rear_scope_phi < math.pi / 2 or (not g.require_facing and 0 < g.rear_scope_phi <= math.pi),
        f"game.rear_scope_phi must be in (0, pi/2) so that two agents cannot be behind each other at once,"
        f" got {g.rear_scope_phi}",
    )
    need(len(g.episode_lengths) >= 1, "game.episode_lengths must list at least one episode length")
    need(all(t >= 1 for t in g.episode_lengths), f"game.episode_lengths must all be >= 1, got {g.episode_lengths}")
    need(g.sensor_noise >= 0, f"game.sensor_noise must be >= 0, got {g.sensor_noise}")
    need(g.min_turn_hold >= 1, f"game.min_turn_hold must be >= 1, got {g.min_turn_hold}")
    need(f.s1 >= 0 and f.s2 >= 0, f"fitness.s1 and fitness.s2 must be >= 0, got {f.s1}, {f.s2}")
    need(
        f.s2_schedule in ("constant", "linear"),
        f"fitness.s2_schedule must be 'constant' or 'linear', got {f.s2_schedule!r}",
    )
    need(f.s2_schedule_begin >= 0 and f.s2_schedule_steps >= 1,
         "fitness.s2_schedule_begin must be >= 0 and fitness.s2_schedule_steps >= 1")
    validate_ga(ga, need)
