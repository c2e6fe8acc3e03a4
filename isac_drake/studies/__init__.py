"""Studies built from runs and the SMC core: the paper's evaluation report,
the reflex study, their figures."""
