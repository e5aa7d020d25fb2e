"""Every number of the PCE model, in one frozen dataclass tree.

Follows pce/simulation.py (the `Simulation` dataclass and its `__check_params__`), pce/gen_structure.py
(`build_structure`, `DEFAULT_GEN_STRUCTURE`), pce/agent.py and pyevolver/evolution.py (MIN_SEARCH_VALUE,
MAX_SEARCH_VALUE) of the toolkit. Defaults are the toolkit's own defaults (its `Simulation` dataclass), so
`PCEParams()` is the toolkit's `Simulation()`; `from_toolkit` maps a toolkit simulation.json onto these fields.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from tt_jax.config import _build, ConfigError, GAParams, Sections, validate_ga  # the strict JSON loader

Range = tuple[float, float]


@dataclass(frozen=True)
class EnvParams:
    """pce/environment.py: a ring with two agents, their shadows and the objects, all of one width."""

    length: float = 300.0  # env_length: the ring's circumference
    width: float = 4.0  # agent_width: two bodies touch when their centres are <= width apart on the ring
    shadow_delta: float = 75.0  # each shadow trails its agent by this (the toolkit's default env_length / 4)
    no_shadow: bool = False  # True: no shadows at all
    objects_facing_agents: bool = True  # object i is felt only by agent i (else every agent feels every object)
    num_objects: int = 2  # must be 2 (one per agent) when objects face their agents


@dataclass(frozen=True)
class AgentParams:
    """pce/agent.py, pyevolver/ctrnn.py and the genotype structure of pce/gen_structure.build_structure:
    1 sensor -> n CTRNN neurons -> 2 motors; one gene per scalar (gain, bias, tau), one per weight."""

    num_neurons: int = 2
    step_size: float = 0.1  # brain_step_size: the Euler step of the CTRNN
    init_state: float = 0.0  # every neuron's state at the start of a trial
    neural_gain: float = 1.0  # not evolved: gen_structure's "neural_gains" default
    gene_range: Range = (-1.0, 1.0)  # pyevolver's MIN_SEARCH_VALUE, MAX_SEARCH_VALUE: what a gene spans
    sensor_gain_range: Range = (1.0, 10.0)  # each gene maps linearly onto its range (utils.linmap)
    sensor_bias_range: Range = (-3.0, 3.0)
    sensor_weight_range: Range = (-8.0, 8.0)
    tau_range: Range = (1.0, 2.0)  # one tau gene for all neurons
    bias_range: Range = (-3.0, 3.0)  # one bias gene for all neurons
    weight_range: Range = (-8.0, 8.0)
    motor_gain_range: Range = (1.0, 10.0)  # one gain gene for both motors
    motor_bias_range: Range = (-3.0, 3.0)  # one bias gene for both motors
    motor_weight_range: Range = (-8.0, 8.0)


@dataclass(frozen=True)
class TrialParams:
    """pce/simulation.py `prepare_simulation` and `prepare_trial`."""

    num_steps: int = 500
    num_trials: int = 10
    sim_seed: int = 0  # numpy RandomState seed of the start positions (fixed across generations)
    alternate_sides: bool = False  # False: agent 0 always faces out (its motors reversed), agent 1 in


@dataclass(frozen=True)
class PerformanceParams:
    """pce/simulation.py `compute_trial_performance` and the aggregation in `run_simulation`."""

    function: str = "OVERLAPPING_STEPS"  # "DISTANCE" (what the published runs use) or "OVERLAPPING_STEPS"
    aggregation: str = "MIN"  # over trials: "MIN" or "MEAN"
    transient_period: bool = False  # score only the second half of each trial
    normalize: bool = True  # OVERLAPPING_STEPS: a fraction of the steps instead of a count


FUNCTIONS = ("DISTANCE", "OVERLAPPING_STEPS")
AGGREGATIONS = ("MIN", "MEAN")


@dataclass(frozen=True)
class PCEParams:
    env: EnvParams = field(default_factory=EnvParams)
    agent: AgentParams = field(default_factory=AgentParams)
    trials: TrialParams = field(default_factory=TrialParams)
    performance: PerformanceParams = field(default_factory=PerformanceParams)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "PCEParams":
        params = _build(cls, data, "pce")
        validate(params)
        return params

    @classmethod
    def from_toolkit(cls, sim: dict) -> "PCEParams":
        """The parameters of a toolkit simulation.json (its `Simulation` fields). The GA's fields (num_pop,
        pop_size, self_pairing, num_cores) say how pairs are formed, not how a pair plays, and are ignored
        here (pubdata forms the pairs); anything else unknown, or a setting this model lacks, is refused."""
        if not isinstance(sim, dict):
            raise ConfigError(f"simulation settings must be a JSON object, got {type(sim).__name__}")
        known = set(TOOLKIT_KEYS) | {"num_pop", "pop_size", "self_pairing", "num_cores"}
        unknown = sorted(set(sim) - known)
        if unknown:
            raise ConfigError(f"unknown simulation setting {unknown[0]!r}; known: {', '.join(sorted(known))}")
        if sim.get("num_agents", 2) != 2:
            raise ConfigError(f"num_agents must be 2 (the tasks implemented here), got {sim['num_agents']!r}")
        sections: dict[str, dict] = {"env": {}, "agent": {}, "trials": {}, "performance": {}}
        for key, value in sim.items():
            if key in TOOLKIT_KEYS and TOOLKIT_KEYS[key] is not None:
                section, name = TOOLKIT_KEYS[key]
                sections[section][name] = value
        if sections["env"].get("shadow_delta", 0) is None:  # the toolkit's default: a quarter of the ring
            sections["env"]["shadow_delta"] = float(sim.get("env_length", EnvParams.length)) / 4
        return cls.from_dict(sections)


# toolkit Simulation field -> (section, field) here; None: checked above, no field of its own
TOOLKIT_KEYS: dict[str, tuple[str, str] | None] = {
    "num_agents": None,
    "num_neurons": ("agent", "num_neurons"),
    "brain_step_size": ("agent", "step_size"),
    "init_state": ("agent", "init_state"),
    "num_steps": ("trials", "num_steps"),
    "num_trials": ("trials", "num_trials"),
    "alternate_sides": ("trials", "alternate_sides"),
    "sim_seed": ("trials", "sim_seed"),
    "objects_facing_agents": ("env", "objects_facing_agents"),
    "env_length": ("env", "length"),
    "num_objects": ("env", "num_objects"),
    "agent_width": ("env", "width"),
    "no_shadow": ("env", "no_shadow"),
    "shadow_delta": ("env", "shadow_delta"),
    "performance_function": ("performance", "function"),
    "transient_period": ("performance", "transient_period"),
    "aggregation_function": ("performance", "aggregation"),
    "normalize_perf": ("performance", "normalize"),
}


def validate(p: PCEParams) -> None:
    """Refuse what the toolkit refuses (`__check_params__`) and what cannot run."""
    def need(ok: bool, message: str) -> None:
        if not ok:
            raise ConfigError(message)

    need(p.env.length > 0, f"pce.env.length must be > 0, got {p.env.length}")
    need(p.env.width >= 0, f"pce.env.width must be >= 0, got {p.env.width}")
    need(p.env.num_objects >= 0, f"pce.env.num_objects must be >= 0, got {p.env.num_objects}")
    need(not p.env.objects_facing_agents or p.env.num_objects == 2,
         f"pce.env.num_objects must be 2 (one per agent) when objects_facing_agents, got {p.env.num_objects}")
    need(p.agent.num_neurons >= 1, f"pce.agent.num_neurons must be >= 1, got {p.agent.num_neurons}")
    need(p.agent.step_size > 0, f"pce.agent.step_size must be > 0, got {p.agent.step_size}")
    for name in ("gene_range", "sensor_gain_range", "sensor_bias_range", "sensor_weight_range", "tau_range",
                 "bias_range", "weight_range", "motor_gain_range", "motor_bias_range", "motor_weight_range"):
        low, high = getattr(p.agent, name)
        need(low < high, f"pce.agent.{name} must be [low, high] with low < high, got [{low}, {high}]")
    need(p.agent.tau_range[0] > 0, f"pce.agent.tau_range must be positive, got {list(p.agent.tau_range)}")
    need(p.trials.num_steps >= 2, f"pce.trials.num_steps must be >= 2, got {p.trials.num_steps}")
    need(p.trials.num_trials >= 1, f"pce.trials.num_trials must be >= 1, got {p.trials.num_trials}")
    need(0 <= p.trials.sim_seed < 2**32, f"pce.trials.sim_seed must be in [0, 2^32), got {p.trials.sim_seed}")
    need(p.performance.function in FUNCTIONS,
         f"pce.performance.function must be one of {', '.join(FUNCTIONS)}, got {p.performance.function!r}"
         " (the toolkit's SHANNON_ENTROPY, MI and TE are not implemented)")
    need(p.performance.aggregation in AGGREGATIONS,
         f"pce.performance.aggregation must be one of {', '.join(AGGREGATIONS)}, got {p.performance.aggregation!r}")


@dataclass(frozen=True)
class PCEGAParams(GAParams):
    """tt-jax's elitist GA with the toolkit's population settings (pce/main.py, pyevolver 0.7.0) where they map:
    - population 48 (pub_data's pop_size) and "same_genome": genome i carries agents A_i and B_i, which play
      only each other and are selected together, as the toolkit's two aligned populations without shuffling
      (its CS2 runs, `--noshuffle`); "two_populations" plays all P x P pairs (P times the games);
    - elites 2: the toolkit's elitist_fraction 0.05 of 48, rounded (floor(48 * 0.05 + 0.5));
    - mutation: every gene (rate 1) perturbed by N(0, 0.1^2), so that a child's expected squared step,
      G * 0.1^2 = 0.1 for the 10 genes of one neuron, is the toolkit's mutation variance 0.1 (pyevolver moves the
      whole genotype along a random unit vector by N(0, 0.1) in variance); genes clipped to [-1, 1] as there;
    - 2,000 generations, as pub_data.
    Not the toolkit's: fitness-proportional roulette selection with uniform crossover (mating fraction 0.85):
    offspring here copy an elite, which keeps the engine's GA (and its determinism and resume tests) shared by
    every task. The GA's mutation is thus the one difference from the toolkit's evolution to keep in mind."""

    population: int = 48
    structure: str = "same_genome"
    elites: int = 2
    mutation_rate: float = 1.0
    mutation_sigma: float = 0.1
    mutation_sigma_end: float = 0.1
    generations: int = 2000


@dataclass(frozen=True)
class PCEConfig(Sections):
    """A perceptual crossing evolution (tt_jax.pce.task): the model's parameters and the GA's."""

    task: str = "perceptual_crossing"
    pce: PCEParams = field(default_factory=PCEParams)
    ga: PCEGAParams = field(default_factory=PCEGAParams)

    @classmethod
    def validate(cls, config) -> None:
        if config.task != "perceptual_crossing":
            raise ConfigError(f"task must be 'perceptual_crossing' in a PCE config, got {config.task!r}")
        validate(config.pce)

        def need(ok: bool, message: str) -> None:
            if not ok:
                raise ConfigError(message)

        validate_ga(config.ga, need)
        need(config.ga.structure != "one_population",
             "ga.structure 'one_population' is not offered for perceptual crossing (the toolkit's self-pairing, a "
             "genome with its own clone, is another design); use 'same_genome' or 'two_populations'")
