"""The recurrent network of paper eqs. (3)-(6) and its flat genome.

    h_j(t) = g( sum_i w_ij y_i(t) + sum_l w'_lj c_l(t-1) + b1_j )     (3)
    z_k(t) = g( sum_j u_jk h_j(t) + b2_k )                            (4)
    c_l(t) = g( sum_j u'_jl h_j(t) + b3_l )                           (5)
    g(x)   = 1 / (1 + exp(-x))                                        (6)

Outputs z_1, z_2 drive the motors; z_3..z_5 predict the agent's own next input (its partner's next relative
position). A genome is one flat float32 vector; `unflatten` is the only place that knows its layout.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import jax
import jax.numpy as jnp

from tt_jax.turn_taking.config import NetworkParams, VehicleParams

N_INPUT = 3  # I: bearing, distance, relative heading of the partner
N_MOTOR = 2  # f1, f2
N_PREDICT = 3  # the partner's next (bearing, distance, heading)
N_OUTPUT = N_MOTOR + N_PREDICT  # K


class Weights(NamedTuple):
    w: jax.Array  # input -> hidden [I, J]
    w_context: jax.Array  # w': context -> hidden [L, J]
    b1: jax.Array  # [J]
    u: jax.Array  # hidden -> output [J, K]
    b2: jax.Array  # [K]
    u_context: jax.Array  # u': hidden -> context [J, L]
    b3: jax.Array  # [L]


class NetOutput(NamedTuple):
    f1: jax.Array
    f2: jax.Array
    prediction: jax.Array  # [3, ...], in (0, 1) like the encoded inputs
    context: jax.Array  # c(t) [L, ...], fed back at t + 1


def shapes(params: NetworkParams) -> dict[str, tuple[int, ...]]:
    J, L = params.hidden, params.context
    return dict(w=(N_INPUT, J), w_context=(L, J), b1=(J,), u=(J, N_OUTPUT), b2=(N_OUTPUT,), u_context=(J, L), b3=(L,))


def genome_size(params: NetworkParams) -> int:
    """D: 158 for the paper's (I, K, J, L) = (3, 5, 10, 3)."""
    return sum(math.prod(s) for s in shapes(params).values())


def unflatten(genome: jax.Array, params: NetworkParams) -> Weights:
    """The weights of a genome [D], or of a batch of genomes on trailing axes [D, ...]: fields [*shape, ...]."""
    parts, start = {}, 0
    batch = genome.shape[1:]
    for name, shape in shapes(params).items():
        size = math.prod(shape)
        parts[name] = genome[start : start + size].reshape(*shape, *batch)
        start += size
    return Weights(**parts)


def affine(x, w, b):
    """sum_i x_i w_ij + b_j for x [I, ...], w [I, J, ...], b [J, ...]: a chain of multiply-adds over i = 0, 1, ...

    Every operand keeps the batch (games, agents) on its trailing axes, so each term is elementwise work over
    the batch that XLA:CPU fuses with the sigmoid around it and vectorises. The same sums as a vmapped batch of
    tiny [1, I] x [I, J] products were the largest cost of a generation (3x slower, measured in the speed issue).
    Plain multiplies and adds in a fixed order also round the same way on every platform and for any batch.
    """
    out = b
    for i in range(w.shape[0]):
        out = out + x[i][None] * w[i]
    return out


def step(weights: Weights, y: jax.Array, context: jax.Array, net: NetworkParams, vehicle: VehicleParams) -> NetOutput:
    """One neural step: inputs y(t) [3, ...] and c(t-1) [L, ...] to motor forces, predictions and c(t)."""
    h = jax.nn.sigmoid(affine(context, weights.w_context, affine(y, weights.w, weights.b1)))  # eq. (3)
    z = jax.nn.sigmoid(affine(h, weights.u, weights.b2))  # eq. (4)
    c = jax.nn.sigmoid(affine(h, weights.u_context, weights.b3))  # eq. (5)
    force = vehicle.force_max * (2 * z[:N_MOTOR] - 1)  # motor outputs map symmetrically to +-force_max
    return NetOutput(f1=force[0], f2=force[1], prediction=z[N_MOTOR:], context=c)


def initial_context(params: NetworkParams) -> jax.Array:
    return jnp.full((params.context,), params.context_init)


def random_genomes(key: jax.Array, n: int, params: NetworkParams) -> jax.Array:
    """n random genomes [n, D], weights ~ N(0, init_scale^2)."""
    return params.init_scale * jax.random.normal(key, (n, genome_size(params)), jnp.float32)
