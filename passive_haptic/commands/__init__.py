"""One module per `passive-haptic` subcommand."""
