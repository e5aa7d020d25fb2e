"""Batch evaluation: a generation's games in one compiled call (evaluate), and replays of archived agents for
the analyses (replay). Built on the model; knows nothing of the GA or the archive."""
