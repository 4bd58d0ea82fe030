"""The Gymnasium environments."""

from .quarter_car import QuarterCarEnv

__all__ = ["QuarterCarEnv"]
