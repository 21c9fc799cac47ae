"""The command line: the ``gpc-verify`` entry point, its help texts, the console output and ``explain``."""
