"""What a person runs: the `isac-smc` command line (parse and print only),
the interactive console session, replay and plots. Imported by nothing."""
