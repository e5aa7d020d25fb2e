"""The study's machinery, shared by every model: the registered plan (plan), the one decision rule that gives
every verdict word (decision), matched windows (windows), statistics (stats), and what every analysis writes
and reads of an archive (common). Model-free: a model's analyses import it, never the other way."""
