"""The `shade` command (installed as the `shade_cli` package)."""
