"""Application layer: the pygame-ce + pygame-gui program and the command-line glue.

The only layer that imports pygame; it never does so at import time of this package.
"""
