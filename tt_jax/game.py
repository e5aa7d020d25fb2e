"""One turn-taking game: two agents, one from each population, as a `lax.scan` over neural steps.

Each neural step t:
  1. each agent senses its partner, y(t), plus uniform sensor noise in [-noise_amplitude, noise_amplitude];
  2. its network (eqs. 3-6) gives two motor forces, a prediction of y(t+1) and new context units;
  3. both vehicles advance one neural step (eqs. 1-2, `substeps` Runge-Kutta steps);
  4. from the new positions: the turn flags g_a(t), g_b(t) (eq. 9) and the prediction errors
     P_a(t) = |y_a(t+1) - prediction_a(t)|^2 (eq. 11), measured against the noise-free inputs.
"""

from __future__ import annotations

import functools
from typing import NamedTuple, Optional

import jax
import jax.numpy as jnp

from tt_jax import network, sensors, vehicle
from tt_jax.config import Config


class Trace(NamedTuple):
    """Per-step record of a game, each field [steps] (or, for the vehicle states, fields of [steps])."""

    turn_a: jax.Array  # g_a(t): a is in b's rear scope, i.e. a has its turn
    turn_b: jax.Array
    prediction_error_a: jax.Array  # P_a(t)
    prediction_error_b: jax.Array
    a: Optional[vehicle.VehicleState] = None  # positions and headings after each step, when recorded
    b: Optional[vehicle.VehicleState] = None


def start_states(config: Config) -> tuple[vehicle.VehicleState, vehicle.VehicleState]:
    g = config.game
    return vehicle.initial_state(*g.start_a, g.heading_a), vehicle.initial_state(*g.start_b, g.heading_b)


def sensor_noise(key: jax.Array, steps: int, amplitude) -> jax.Array:
    """Uniform noise in [-amplitude, amplitude] for each agent's three input neurons at every step: [steps, 2, 3]."""
    return amplitude * jax.random.uniform(key, (steps, 2, network.N_INPUT), minval=-1.0, maxval=1.0)


class GameState(NamedTuple):
    """What carries over from one neural step to the next."""

    a: vehicle.VehicleState
    b: vehicle.VehicleState
    inputs_a: jax.Array  # y_a(t), noise-free: a's view of b
    inputs_b: jax.Array
    context_a: jax.Array  # c_a(t - 1)
    context_b: jax.Array


def initial_game_state(config: Config) -> GameState:
    a, b = start_states(config)
    context = network.initial_context(config.network)
    net = config.network
    return GameState(a, b, sensors.sensor_inputs(a, b, net), sensors.sensor_inputs(b, a, net), context, context)


def step(weights_a, weights_b, s: GameState, noise_t, config: Config, record: bool = False):
    """One neural step of the game (steps 1-4 above): (next state, this step's Trace record)."""
    net, veh, game = config.network, config.vehicle, config.game
    out_a = network.step(weights_a, s.inputs_a + noise_t[0], s.context_a, net, veh)
    out_b = network.step(weights_b, s.inputs_b + noise_t[1], s.context_b, net, veh)
    a = vehicle.advance(s.a, out_a.f1, out_a.f2, veh)
    b = vehicle.advance(s.b, out_b.f1, out_b.f2, veh)
    inputs_a, inputs_b = sensors.sensor_inputs(a, b, net), sensors.sensor_inputs(b, a, net)
    record_t = Trace(
        turn_a=sensors.has_turn(a, b, game),
        turn_b=sensors.has_turn(b, a, game),
        # P(t), eq. (11): each prediction of the partner's next relative position against the noise-free y(t+1)
        prediction_error_a=jnp.sum((out_a.prediction - inputs_a) ** 2),
        prediction_error_b=jnp.sum((out_b.prediction - inputs_b) ** 2),
        a=a if record else None,
        b=b if record else None,
    )
    return GameState(a, b, inputs_a, inputs_b, out_a.context, out_b.context), record_t


def run(genome_a, genome_b, state: GameState, noise: jax.Array, config: Config, record: bool = False):
    """Continue a game from `state` for len(noise) steps; returns (final state, Trace of those steps)."""
    weights_a, weights_b = network.unflatten(genome_a, config.network), network.unflatten(genome_b, config.network)
    return jax.lax.scan(lambda s, z: step(weights_a, weights_b, s, z, config, record), state, noise)


def rollout(genome_a, genome_b, noise: jax.Array, config: Config, record: bool = False) -> Trace:
    """A whole game driven by a given noise sequence [steps, 2, 3]; the number of steps is noise's length."""
    return run(genome_a, genome_b, initial_game_state(config), noise, config, record)[1]


@functools.partial(jax.jit, static_argnames=("params", "steps", "record"))
def play(genome_a, genome_b, key, params: Config, steps: int, noise_amplitude=0.0, record: bool = True) -> Trace:
    """Play one game of `steps` neural steps. Noise is off unless `noise_amplitude` is given (analyses are
    noise-free by default; evolution uses `params.game.sensor_noise`)."""
    return rollout(genome_a, genome_b, sensor_noise(key, steps, noise_amplitude), params, record)
