"""The study's machinery, shared by every model: the registered plan (plan), the one decision rule that gives
every verdict word (decision, words), statistics (stats), the workflow's schedule (schedule), and what every
analysis writes and reads (common). Model-free: a model's analyses import it, never the other way (a model's own
labels, as turn-taking's matched windows of regular and chaotic pairs, live in its analysis folder)."""
