"""The verdict words: the only words a row of a study can get, one enum that the decision, the sequential walk,
the power simulation, the tables and the forest plot's colours all key off. Each member is its own text (a
str), so it is written to JSON, compared with a word read back from JSON, and used as a dict key exactly as the
text is."""

from __future__ import annotations

from enum import Enum


class Word(str, Enum):
    REPRODUCED = "reproduced"  # Holm-corrected p < alpha, more seeds on the paper's side
    CONTRADICTED = "contradicted"  # Holm-corrected p < alpha, more seeds on the other side
    NO_EFFECT = "no effect"  # the interval inside the negligible band
    TOO_FEW = "inconclusive (too few seeds)"  # fewer defined seeds than n_min
    UNDEFINED = "inconclusive (undefined)"  # enough seeds measured, too few defined (the plans that register it)
    INCONCLUSIVE = "inconclusive"  # anything else
    NOT_TESTED = "not tested"  # a row in no family

    # the text, wherever the word is printed, formatted or hashed (Enum's own would be "Word.REPRODUCED" and the
    # name's hash, so that a word read back from JSON would miss it as a key)
    __str__ = str.__str__
    __format__ = str.__format__
    __hash__ = str.__hash__


# the words that decide a row: a look stops for a row once it has one of them
DECIDED = (Word.REPRODUCED, Word.CONTRADICTED, Word.NO_EFFECT)
