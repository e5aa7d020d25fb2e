"""One PCE trial: genotype -> phenotype, the CTRNN's Euler step, the touch sensor, the motors, the ring.

Follows, in the toolkit (oist/ecsu-cnru-pce-simulation at 6840b13):
- pce/gen_structure.py `build_structure` (the gene layout) and pce/agent.py `Agent.genotype_to_phenotype`
  with pce/utils.py `linmap` (genes in [-1, 1] mapped linearly onto each range): `phenotype`;
- pyevolver 0.7.0 pyevolver/ctrnn.py `BrainCTRNN.compute_derivatives`, `euler_step`, `compute_output`:
  `ctrnn_step`;
- pce/environment.py `Environment.compute_agents_signals` and `wrap_around_diff`: `touch`;
- pce/agent.py `compute_brain_input`, `compute_motor_outputs`, `get_velocity`, and
  pce/environment.py `make_one_step`: `step`; pce/simulation.py `run_simulation`'s step loop: `trial`.

Arithmetic is written in the toolkit's order of operations (e.g. h * ((1 / tau) * ((-y + o W) + I))), and the
sigmoid is scipy's expit, 1 / (1 + exp(-x)), spelt out, so that a float64 step differs from the toolkit's numpy
step only in the last bit of a few operations (XLA:CPU contracts a * b + c into FMAs and has its own exp; numpy's
dot goes through OpenBLAS). Matrix-vector products are in-order sums over the neurons rather than a dot, so
that the summation order does not depend on the backend's matmul.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from tt_jax.pce.config import AgentParams, EnvParams, PCEParams


class Phenotype(NamedTuple):
    """One agent's body and brain (each field may carry leading batch axes, e.g. the agent axis of a pair)."""

    sensor_gain: jax.Array  # []
    sensor_bias: jax.Array  # []
    sensor_weights: jax.Array  # [n]: sensor -> neuron j
    tau: jax.Array  # [] one time constant for all neurons
    bias: jax.Array  # [] one bias for all neurons
    gain: jax.Array  # [] not evolved (AgentParams.neural_gain)
    weights: jax.Array  # [n, n]: weights[i, j] from neuron i to neuron j
    motor_gain: jax.Array  # [] one gain for both motors
    motor_bias: jax.Array  # [] one bias for both motors
    motor_weights: jax.Array  # [n, 2]: neuron i -> motor k (k = 0 left, 1 right)


def genotype_layout(n: int) -> dict[str, tuple[int, int]]:
    """gen_structure.build_structure's gene indexes, as [start, stop) per field, in its order."""
    sizes = dict(sensor_gain=1, sensor_bias=1, sensor_weights=n, tau=1, bias=1, weights=n * n,
                 motor_gain=1, motor_bias=1, motor_weights=2 * n)
    layout, start = {}, 0
    for name, size in sizes.items():
        layout[name] = (start, start + size)
        start += size
    return layout


def genotype_size(n: int) -> int:
    """n^2 + 3n + 6: 10, 24 and 34 genes for the published runs' 1, 3 and 4 neurons."""
    return max(stop for _, stop in genotype_layout(n).values())


def linmap(v, rin, rout):
    """utils.linmap, term for term: v in range rin mapped linearly onto range rout."""
    a, b = rin
    c, d = rout
    return ((c + d) + (d - c) * ((2 * v - (a + b)) / (b - a))) / 2


def phenotype(genotype: jax.Array, p: AgentParams) -> Phenotype:
    """Agent.genotype_to_phenotype for one genotype [G]. Weight genes are row-major: neural weights reshape to
    [n, n] (from, to), motor weights to [n, 2]; the toolkit's tiling of a scalar gene is a broadcast here."""
    n = p.num_neurons
    ranges = dict(sensor_gain=p.sensor_gain_range, sensor_bias=p.sensor_bias_range,
                  sensor_weights=p.sensor_weight_range, tau=p.tau_range, bias=p.bias_range,
                  weights=p.weight_range, motor_gain=p.motor_gain_range, motor_bias=p.motor_bias_range,
                  motor_weights=p.motor_weight_range)
    shapes = dict(sensor_weights=(n,), weights=(n, n), motor_weights=(n, 2))
    fields = {}
    for name, (start, stop) in genotype_layout(n).items():
        genes = genotype[start:stop].reshape(shapes.get(name, ()))
        fields[name] = linmap(genes, p.gene_range, ranges[name])
    fields["gain"] = jnp.asarray(p.neural_gain, genotype.dtype)
    return Phenotype(**fields)


def expit(x):
    """scipy.special.expit as scipy computes it: 1 / (1 + exp(-x))."""
    return 1.0 / (1.0 + jnp.exp(-x))


def vec_mat(v, m):
    """v [n] times m [n, k]: sum_i v_i m[i, :], summed in order of i."""
    total = v[0] * m[0]
    for i in range(1, v.shape[0]):
        total = total + v[i] * m[i]
    return total


def ctrnn_output(y, ph: Phenotype):
    """BrainCTRNN.compute_output: o = expit(gain (y + bias))."""
    return expit(ph.gain * (y + ph.bias))


def ctrnn_step(y, o, inputs, ph: Phenotype, step_size: float):
    """BrainCTRNN.euler_step: y += h (1/tau) (-y + o W + I), then the new outputs. y, o, inputs: [n]."""
    dy = step_size * ((1 / ph.tau) * ((-y + vec_mat(o, ph.weights)) + inputs))
    y = y + dy
    return y, ctrnn_output(y, ph)


def ring_distance(a, b, length):
    """Environment.wrap_around_diff: the shorter way round the ring between positions a and b."""
    d = jnp.abs(a - b)
    return jnp.minimum(length - d, d)


def touch(pos, objects, env: EnvParams):
    """Environment.compute_agents_signals for two agents: 1.0 where agent a is within `width` of its partner,
    of its partner's shadow, or of its object (objects_facing_agents) / of any object; pos [2], objects [O]."""
    partner = pos[::-1]
    near = ring_distance(pos, partner, env.length) <= env.width
    if not env.no_shadow:
        partner_shadow = jnp.remainder(partner - env.shadow_delta, env.length)
        near = near | (ring_distance(pos, partner_shadow, env.length) <= env.width)
    if env.objects_facing_agents:
        near = near | (ring_distance(pos, objects, env.length) <= env.width)
    elif objects.shape[0]:
        near = near | jnp.any(ring_distance(pos[:, None], objects[None, :], env.length) <= env.width, axis=1)
    return near.astype(pos.dtype)


class AgentState(NamedTuple):
    y: jax.Array  # [n] neural states
    o: jax.Array  # [n] neural outputs


def agent_step(state: AgentState, signal, ph: Phenotype, reverse, step_size: float):
    """Agent.compute_brain_input, euler_step, compute_motor_outputs and get_velocity for one agent:
    the velocity is right motor - left motor, negated for an agent that faces out."""
    sensor = ph.sensor_gain * expit(signal + ph.sensor_bias)
    y, o = ctrnn_step(state.y, state.o, sensor * ph.sensor_weights, ph, step_size)
    motors = ph.motor_gain * expit(vec_mat(o, ph.motor_weights) + ph.motor_bias)
    velocity = motors[1] - motors[0]
    return AgentState(y, o), jnp.where(reverse, -velocity, velocity)


def trial(pair: Phenotype, start, objects, reverse, params: PCEParams):
    """One trial of a pair (Phenotype fields with a leading agent axis of 2): the agents' positions at every
    step [num_steps, 2], each taken before that step's move (what the toolkit scores)."""
    a = params.agent
    y0 = jnp.full((2, a.num_neurons), a.init_state, start.dtype)
    state0 = AgentState(y0, jax.vmap(ctrnn_output)(y0, pair))  # Agent.init_params: outputs of the start state
    act = jax.vmap(agent_step, in_axes=(0, 0, 0, 0, None))

    def step(carry, _):
        pos, state = carry
        # every agent senses the positions before anyone moves, then both move and the ring wraps
        state, velocity = act(state, touch(pos, objects, params.env), pair, reverse, a.step_size)
        return (jnp.remainder(pos + velocity, params.env.length), state), pos

    _, positions = jax.lax.scan(step, (start, state0), length=params.trials.num_steps)
    return positions
