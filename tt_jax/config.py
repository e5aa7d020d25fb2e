"""What every task's config shares: sections of frozen dataclasses loaded strictly from JSON (`Sections`), the
GA's section (`GAParams`, the same for every task) and the one error a bad config raises (`ConfigError`).

A run saves its config as JSON beside its archive, and `from_json` refuses anything it does not know, so a config
file can never silently mean something other than what it says. Each model's numbers are its own folder's
`config.py` (`tt_jax.turn_taking.config`, `tt_jax.pce.config`).
"""

from __future__ import annotations

import dataclasses
import json
import typing
from dataclasses import dataclass


class ConfigError(ValueError):
    """An impossible or malformed configuration; the message says what is wrong and how to fix it."""


STRUCTURES = ("two_populations", "one_population", "same_genome")


@dataclass(frozen=True)
class GAParams:
    """The elitist GA over two populations."""

    population: int = 15  # P
    structure: str = "two_populations"  # section 4.1: "two_populations", "one_population" or "same_genome"
    elites: int = 4  # E
    mutation_rate: float = 0.1  # probability that a gene of an offspring is perturbed
    mutation_sigma: float = 0.3  # standard deviation of the Gaussian perturbation
    mutation_schedule: str = "constant"  # optax schedule of mutation_sigma: "constant" or "linear"
    mutation_sigma_end: float = 0.3  # the linear schedule's end value
    mutation_schedule_steps: int = 10000  # generations over which the linear schedule runs
    generations: int = 10000  # default run length
    checkpoint_every: int = 100  # generations per orbax step


class Sections:
    """A run's config as JSON: sections of frozen dataclasses, loaded strictly (unknown keys and wrong types
    refused) and validated. Shared by every task's config (tt_jax.tasks): a subclass says how to `validate`."""

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, sort_keys=True)

    @classmethod
    def validate(cls, config) -> None:
        raise NotImplementedError

    @classmethod
    def from_dict(cls, data: dict):
        config = _build(cls, data, "config")
        cls.validate(config)
        return config

    @classmethod
    def from_json(cls, text: str):
        return cls.from_dict(parse_json(text))

    @classmethod
    def load(cls, path):
        return cls.from_json(read_text(path))

    def replace(self, **sections):
        """`config.replace(ga={"population": 6})`: a copy with some fields of some sections changed."""
        data = self.to_dict()
        for name, changes in sections.items():
            if not isinstance(data.get(name), dict):
                raise ConfigError(f"unknown config section {name!r}; known: "
                                  f"{', '.join(k for k, v in data.items() if isinstance(v, dict))}")
            data[name] = {**data[name], **changes}
        return type(self).from_dict(data)


def parse_json(text: str) -> dict:
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise ConfigError(f"config is not valid JSON ({err.msg} at line {err.lineno}); fix the file") from None


def read_text(path) -> str:
    # UTF-8 whatever the locale: JSON is UTF-8 (RFC 8259), and a file in another encoding (a UTF-16 file from
    # an editor starts with the bytes ff fe) is bad input, one line like any other, not a traceback
    try:
        with open(path, encoding="utf-8") as handle:
            return handle.read()
    except OSError as err:
        raise ConfigError(f"cannot read config file {path}: {err.strerror}") from None
    except UnicodeDecodeError as err:
        raise ConfigError(f"config file {path} is not UTF-8 text (byte {err.object[err.start]:#04x} at position "
                          f"{err.start}); save it as UTF-8 JSON") from None


def _build(cls, data, where: str):
    """Build dataclass `cls` from JSON data, refusing unknown keys and wrong types."""
    if not isinstance(data, dict):
        raise ConfigError(f"{where} must be a JSON object, got {type(data).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ConfigError(f"unknown key {where}.{unknown[0]}; known keys: {', '.join(fields)}")
    hints = typing.get_type_hints(cls)
    values = {}
    for name, value in data.items():
        values[name] = _coerce(hints[name], value, f"{where}.{name}")
    return cls(**values)


def _coerce(hint, value, where: str):
    if dataclasses.is_dataclass(hint):
        return _build(hint, value, where)
    origin = typing.get_origin(hint)
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where} must be a list, got {value!r}")
        args = typing.get_args(hint)
        items = args[:1] * len(value) if args[-1] is Ellipsis else args
        if len(items) != len(value):
            raise ConfigError(f"{where} must have {len(items)} entries, got {len(value)}")
        return tuple(_coerce(h, v, f"{where}[{i}]") for i, (h, v) in enumerate(zip(items, value)))
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where} must be true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where} must be an integer, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where} must be a number, got {value!r}")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where} must be a string, got {value!r}")
        return value
    raise TypeError(f"no JSON coercion for {hint}")  # a programming error, not bad input


def validate_ga(ga: GAParams, need) -> None:
    """The GA's section, the same for every task."""
    need(ga.structure in STRUCTURES, f"ga.structure must be one of {', '.join(STRUCTURES)}, got {ga.structure!r}")
    need(ga.population >= 2, f"ga.population (P) must be >= 2, got {ga.population}")
    need(1 <= ga.elites <= ga.population,
         f"ga.elites (E) must be between 1 and ga.population ({ga.population}), got {ga.elites}")
    need(0 <= ga.mutation_rate <= 1, f"ga.mutation_rate must be in [0, 1], got {ga.mutation_rate}")
    need(ga.mutation_sigma >= 0 and ga.mutation_sigma_end >= 0, "ga.mutation_sigma values must be >= 0")
    need(ga.mutation_schedule in ("constant", "linear"),
         f"ga.mutation_schedule must be 'constant' or 'linear', got {ga.mutation_schedule!r}")
    need(ga.mutation_schedule_steps >= 1, "ga.mutation_schedule_steps must be >= 1")
    need(ga.generations >= 1, f"ga.generations must be >= 1, got {ga.generations}")
    need(ga.checkpoint_every >= 1, f"ga.checkpoint_every must be >= 1, got {ga.checkpoint_every}")
