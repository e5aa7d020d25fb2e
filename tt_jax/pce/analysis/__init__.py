"""PCE analyses: the toolkit's published runs replayed (pubdata) and the ghost study (ghost)."""
