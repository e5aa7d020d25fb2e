"""One turn-taking game: two agents, one from each population, as a `lax.scan` over neural steps.

Each neural step t:
  1. each agent senses its partner, y(t), plus uniform sensor noise in (-noise_amplitude, noise_amplitude);
  2. its network (eqs. 3-6) gives two motor forces, a prediction of y(t+1) and new context units;
  3. both vehicles advance one neural step (eqs. 1-2, `substeps` Runge-Kutta steps);
  4. from the new positions: the turn flags g_a(t), g_b(t) (eq. 9) and the prediction errors
     P_a(t) = |y_a(t+1) - prediction_a(t)|^2 (eq. 11), measured against the noise-free inputs, and beside it
     the error of the persistence forecast Q_a(t) = |y_a(t+1) - y_a(t)|^2, the baseline of a prediction skill.
"""

from __future__ import annotations

import functools
from typing import NamedTuple, Optional

import jax
import jax.numpy as jnp

from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model import network, noise, sensors, vehicle


class Trace(NamedTuple):
    """Per-step record of a game, each field [steps] (or, for the vehicle states, fields of [steps])."""

    turn_a: jax.Array  # g_a(t): a is in b's rear scope, i.e. a has its turn
    turn_b: jax.Array
    prediction_error_a: jax.Array  # P_a(t)
    prediction_error_b: jax.Array
    a: Optional[vehicle.VehicleState] = None  # positions and headings after each step, when recorded
    b: Optional[vehicle.VehicleState] = None
    prediction_a: Optional[jax.Array] = None  # a's three predictions of y_a(t+1) [steps, 3], when recorded
    prediction_b: Optional[jax.Array] = None
    inputs_a: Optional[jax.Array] = None  # what they predicted: the noise-free y_a(t+1) [steps, 3], when recorded
    inputs_b: Optional[jax.Array] = None
    persistence_error_a: Optional[jax.Array] = None  # Q_a(t) = |y_a(t+1) - y_a(t)|^2, noise-free: "no change"
    persistence_error_b: Optional[jax.Array] = None


def start_states(config: Config) -> tuple[vehicle.VehicleState, vehicle.VehicleState]:
    g = config.game
    return vehicle.initial_state(*g.start_a, g.heading_a), vehicle.initial_state(*g.start_b, g.heading_b)


def sensor_noise(key: jax.Array, steps: int, amplitude) -> jax.Array:
    """Uniform noise in (-amplitude, amplitude) for each agent's three input neurons at every step: [steps, 2, 3],
    counter-based (`tt_jax.turn_taking.model.noise`): a pure function of the game's key, the step, the agent and the
    input."""
    return noise.sensor_noise(key, steps, 2, network.N_INPUT, amplitude)


class GameState(NamedTuple):
    """What carries over from one neural step to the next. Agent a is index 0 of each agent axis, b index 1;
    any batch of games sits on trailing axes."""

    agents: vehicle.VehicleState  # both vehicles, fields [2, ...]
    inputs: jax.Array  # y(t) [3, 2, ...], noise-free: each agent's view of its partner
    context: jax.Array  # c(t - 1) [L, 2, ...]


def agent(agents: vehicle.VehicleState, i: int) -> vehicle.VehicleState:
    """Agent i's vehicle (0: a, 1: b) from the pair's stacked state."""
    return vehicle.VehicleState(*(x[i] for x in agents))


def pair(a: vehicle.VehicleState, b: vehicle.VehicleState) -> vehicle.VehicleState:
    """The pair's stacked state [2, ...] from the two vehicles."""
    return vehicle.VehicleState(*(jnp.stack([x, y]) for x, y in zip(a, b)))


def initial_game_state(config: Config) -> GameState:
    agents = pair(*start_states(config))
    context = network.initial_context(config.network)
    return GameState(agents, sensors.observe(agents, config.network, config.game).inputs,
                     jnp.stack([context, context], axis=-1))


def pair_weights(genome_a, genome_b, config: Config) -> network.Weights:
    """Both agents' weights, the agent axis right before any batch: fields [*shape, 2, ...]."""
    return network.unflatten(jnp.stack([genome_a, genome_b], axis=1), config.network)


def prediction_error(prediction, inputs):
    """P(t), eq. (11): the squared error of the three predictions of the partner's next relative position
    against the noise-free y(t+1), [3, ...] -> [...], summed in a fixed order."""
    squared = (prediction - inputs) ** 2
    return squared[0] + squared[1] + squared[2]


def step(weights: network.Weights, s: GameState, noise_t, config: Config, record: bool = False):
    """One neural step of the game (steps 1-4 above), both agents at once: (next state, this step's Trace
    record). `weights` from `pair_weights`; noise_t [2, 3, ...] (agent, input neuron)."""
    net, veh, game = config.network, config.vehicle, config.game
    out = network.step(weights, s.inputs + jnp.swapaxes(noise_t, 0, 1), s.context, net, veh)
    agents = vehicle.advance(s.agents, out.f1, out.f2, veh)
    view = sensors.observe(agents, net, game)
    error = prediction_error(out.prediction, view.inputs)
    persistence = prediction_error(s.inputs, view.inputs)  # Q(t): the forecast y(t+1) = y(t)
    record_t = Trace(
        turn_a=view.turn[0],
        turn_b=view.turn[1],
        prediction_error_a=error[0],
        prediction_error_b=error[1],
        a=agent(agents, 0) if record else None,
        b=agent(agents, 1) if record else None,
        prediction_a=jnp.moveaxis(out.prediction[:, 0], 0, -1) if record else None,
        prediction_b=jnp.moveaxis(out.prediction[:, 1], 0, -1) if record else None,
        inputs_a=jnp.moveaxis(view.inputs[:, 0], 0, -1) if record else None,
        inputs_b=jnp.moveaxis(view.inputs[:, 1], 0, -1) if record else None,
        persistence_error_a=persistence[0],
        persistence_error_b=persistence[1],
    )
    return GameState(agents, view.inputs, out.context), record_t


def run(genome_a, genome_b, state: GameState, noise_seq: jax.Array, config: Config, record: bool = False):
    """Continue a game from `state` for len(noise_seq) steps (noise [steps, 2, 3, ...]); returns (final state,
    Trace of those steps, fields [steps, ...])."""
    weights = pair_weights(genome_a, genome_b, config)
    return jax.lax.scan(lambda s, z: step(weights, s, z, config, record), state, noise_seq)


def rollout(genome_a, genome_b, noise_seq: jax.Array, config: Config, record: bool = False) -> Trace:
    """A whole game driven by a given noise sequence [steps, 2, 3]; the number of steps is noise's length."""
    return run(genome_a, genome_b, initial_game_state(config), noise_seq, config, record)[1]


@functools.partial(jax.jit, static_argnames=("params", "steps", "record"))
def play(genome_a, genome_b, key, params: Config, steps: int, noise_amplitude=0.0, record: bool = True) -> Trace:
    """Play one game of `steps` neural steps. Noise is off unless `noise_amplitude` is given (analyses are
    noise-free by default; evolution uses `params.game.sensor_noise`)."""
    return rollout(genome_a, genome_b, sensor_noise(key, steps, noise_amplitude), params, record)
