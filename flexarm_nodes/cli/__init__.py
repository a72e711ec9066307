"""The `flexarm` command line."""
