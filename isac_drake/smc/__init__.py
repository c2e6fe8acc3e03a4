"""The SMC learning core. Pure numpy/scipy: never imports pydrake."""
