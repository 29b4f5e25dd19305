"""Stochastic layer: noisy rocket parameters, learned wind uncertainty, Monte Carlo."""
