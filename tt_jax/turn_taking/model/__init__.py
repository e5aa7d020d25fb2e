"""The model: one game of two agents, each equation of the paper in one place (`docs/model.md` maps them).

fastmath (vectorised sin, cos, atan2) -> vehicle (eqs. 1-2) -> network (eqs. 3-6) -> sensors (inputs, rear
scope, eq. 9) -> noise (counter-based sensor noise) -> fitness (eqs. 7-11) -> game (one game as a lax.scan);
reference is a plain NumPy game, the oracle of the tests. Every function broadcasts over trailing batch axes.
"""
