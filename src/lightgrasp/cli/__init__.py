"""Command-line interface: ``lightgrasp <command> ...``."""
