"""The Gymnasium environments."""

from .mcpherson import McPhersonEnv
from .quarter_car import QuarterCarEnv

__all__ = ["McPhersonEnv", "QuarterCarEnv"]
