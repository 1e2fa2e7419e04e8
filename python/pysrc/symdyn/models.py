"""The models symdyn ships with, each with its default parameters."""

from ._symdyn import Model, bicycle, cart_pole, four_bar, n_pendulum_cart

__all__ = ["Model", "bicycle", "cart_pole", "four_bar", "n_pendulum_cart"]
