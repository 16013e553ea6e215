"""Simulation layer: grid mazes, maze files, the generator, A* guidance and the Gymnasium env.

Pure numpy / gymnasium / pyyaml: this package never imports pygame or torch (a test checks).
"""
