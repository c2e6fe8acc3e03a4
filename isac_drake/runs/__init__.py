"""Batches of trials: planning (seeds, ids), the executor-backed runner
(resume, Ctrl-C, manifest) and summaries."""
