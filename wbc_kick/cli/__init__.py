"""The `wbc-kick` command line.

One module per command group, shared argument parsers in :mod:`wbc_kick.cli.args`.
"""
