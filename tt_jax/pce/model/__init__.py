"""The PCE model: start positions (trials), one trial's dynamics, and its performance."""
