"""One generation's games in one compiled call: all P x P pairings x the episode lengths (x seeds), as one
batch on the trailing axes of every array, split over `jax.devices()`.

The games of the three lengths (500, 1000, 1500) are independent, each with its own noise. They run as one
batch in stages, so that no step is computed past a game's end: all games play steps 0-499, the games of
T >= 1000 go on to step 999, and those of T = 1500 to step 1499. That is exactly sum(T) steps per pairing,
where one masked scan of max(T) steps would cost len(T) x max(T) (4,500 against 3,000).

Pairings are split over the devices (padded to a multiple of their number); every game runs on one device
from start to end, so devices never talk, and a game's result does not depend on how many devices there are.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import Mesh, PartitionSpec

from tt_jax.protocol import Evaluation
from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model import fitness, game, network, noise


def play_games(genomes_a, genomes_b, keys, config: Config) -> fitness.GameSummary:
    """Every row pair of genomes_a [N, D] and genomes_b [N, D] at every episode length, with sensor noise;
    keys [lengths, N] give each game its noise. Returns summaries with fields [lengths, N], in config order.

    Inside, the games are a batch on the trailing axes of every array (`game.step` broadcasts over it): that
    keeps each step's work elementwise over contiguous games, which XLA:CPU vectorises; a vmap would put the
    batch first and turn the networks into a batch of tiny matrix products (3x slower)."""
    lengths = config.game.episode_lengths
    n, n_len = genomes_a.shape[0], len(lengths)
    order = sorted(range(n_len), key=lambda i: -lengths[i])  # longest first: the games still running are a prefix
    T = [lengths[i] for i in order]
    # The games are a batch [lengths, N]: the weights [*shape, 2, 1, N] are read by the games of every length
    # through a broadcast, so a step streams one copy of each pairing's weights, not one per length (5 % faster)
    game_keys = jnp.stack([keys[i] for i in order])  # [lengths, N, 2]
    weights = game.pair_weights(genomes_a.T[:, None], genomes_b.T[:, None], config)
    state = jax.tree.map(lambda x: jnp.broadcast_to(x[..., None, None], (*jnp.shape(x), n_len, n)),
                         game.initial_game_state(config))
    amplitude = config.game.sensor_noise
    persistence = fitness.reads_persistence(config.fitness)  # only the skill forms read sum Q
    min_hold = config.game.min_turn_hold

    def draw(keys, t):
        return noise.at_step(keys, t, 2, network.N_INPUT, amplitude)

    def play(carry, keys, start, end):
        # Each step draws the next step's noise (tt_jax.turn_taking.model.noise) and carries it: XLA then writes it
        # once, where drawn inside the step it was fused into, and recomputed by, each of the network's uses of an
        # input. The summaries are tallied in the same scan (fitness.tally): writing every step's record and
        # summing it in a second scan of as many steps cost a tenth of the generation.
        def one_step(carry, t):
            s, total, noise_t = carry
            s, r = game.step(weights, s, noise_t, config)
            total = fitness.tally(total, r.turn_a, r.turn_b, r.prediction_error_a, r.prediction_error_b, min_hold,
                                  *((r.persistence_error_a, r.persistence_error_b) if persistence else ()))
            return (s, total, draw(keys, t + 1)), None
        (state, total, _), _ = jax.lax.scan(one_step, (*carry, draw(keys, start)),
                                            jnp.arange(start, end, dtype=jnp.uint32))
        return state, total

    carry = (state, fitness.empty_tally((n_len, n), persistence))
    finished, start = {}, 0
    for end in sorted(set(T)):
        active = sum(1 for t in T if t >= end)  # the lengths >= end: a prefix of the length axis
        carry = play(jax.tree.map(lambda x: x[..., :active, :], carry), game_keys[:active], start, end)
        finished[end], start = carry[1], end  # the tallies of the games of length `end` are final here

    summaries = [fitness.tallied_summary(jax.tree.map(lambda x: x[j], finished[length]), length)
                 for j, length in enumerate(T)]
    inverse = [order.index(i) for i in range(n_len)]
    return jax.tree.map(lambda *xs: jnp.stack([xs[i] for i in inverse]), *summaries)


def game_keys(key, n_pairs: int, n_lengths: int):
    """Noise keys of one population pair's games: [lengths, pairings]."""
    return jax.random.split(key, n_lengths * n_pairs).reshape(n_lengths, n_pairs, -1)


def play_generation(pops_a, pops_b, keys, config: Config, mesh: Mesh | None = None) -> fitness.GameSummary:
    """All games of S independent runs: pops [S, P, D], one key per run [S]. Fields [S, P_a, P_b, lengths]."""
    S, P = pops_a.shape[0], pops_a.shape[1]
    n_len = len(config.game.episode_lengths)
    ia, ib = (x.ravel() for x in jnp.meshgrid(jnp.arange(P), jnp.arange(P), indexing="ij"))
    genomes_a = pops_a[:, ia].reshape(S * P * P, -1)  # [S * P^2, D], seed-major
    genomes_b = pops_b[:, ib].reshape(S * P * P, -1)
    game_key = jnp.moveaxis(jax.vmap(lambda k: game_keys(k, P * P, n_len))(keys), 0, 1)  # [L, S, P^2, 2]
    game_key = game_key.reshape(n_len, S * P * P, -1)
    summary = _sharded_games(genomes_a, genomes_b, game_key, config, mesh)
    return jax.tree.map(lambda x: jnp.moveaxis(x, 0, -1).reshape(S, P, P, n_len), summary)


def score(games: fitness.GameSummary, config: Config) -> Evaluation:
    """Fitness from the games: F_a = (1/P) sum_b mean_T (s1 F_turn + s2 F_predict), eq. (7).

    The Evaluator calls this outside the compiled games, in NumPy on the host's float32 arrays: the same IEEE
    operations as XLA's, with nothing to compile, and never fused or reordered differently for different batch
    sizes and device counts (compiled with the games, the last bit of a fitness depended on how many runs or
    devices shared the call)."""
    games = jax.tree.map(np.asarray, games)
    mean_over_lengths = pair_scores(games, config)  # [..., P_a, P_b]
    return Evaluation(fitness_a=_mean(mean_over_lengths, axis=-1), fitness_b=_mean(mean_over_lengths, axis=-2),
                      games=games)


def pair_scores(games: fitness.GameSummary, config: Config):
    """mean_T (s1 F_turn + s2 F_predict) of every pairing: [..., P_a, P_b]."""
    return _mean(fitness.game_score(games, config.fitness), axis=-1)


def _mean(x, axis: int):
    """Mean over a short axis, summed in index order (a library mean may pick its order by the array's shape)."""
    parts = np.moveaxis(np.asarray(x), axis, 0)
    total = parts[0]
    for part in parts[1:]:
        total = total + part
    return total / np.float32(parts.shape[0])


def _sharded_games(genomes_a, genomes_b, keys, config: Config, mesh: Mesh | None):
    if mesh is None or mesh.size == 1:
        return play_games(genomes_a, genomes_b, keys, config)
    n = genomes_a.shape[0]
    pad = -n % mesh.size  # dummy pairings (copies of the first) so that every device gets as many
    if pad:
        genomes_a, genomes_b = (jnp.concatenate([g, jnp.repeat(g[:1], pad, 0)]) for g in (genomes_a, genomes_b))
        keys = jnp.concatenate([keys, jnp.repeat(keys[:, :1], pad, 1)], axis=1)
    spec = PartitionSpec("games")
    sharded = jax.shard_map(
        lambda a, b, k: play_games(a, b, k, config), mesh=mesh,
        in_specs=(spec, spec, PartitionSpec(None, "games")), out_specs=PartitionSpec(None, "games"),
        check_vma=False,  # the games' common start state is a constant, not a per-device value
    )
    return jax.tree.map(lambda x: x[:, :n], sharded(genomes_a, genomes_b, keys))
