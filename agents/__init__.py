"""Agents layer: the DDQN family, baselines, the steppable trainer, evaluation and studies.

Imports sim, torch, numpy, stable-baselines3, scipy and matplotlib (Agg); never pygame.
"""
