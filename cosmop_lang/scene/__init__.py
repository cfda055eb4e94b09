"""Scene descriptions M = <O, D, a, B, W> (paper §II-C): the data model and its file formats."""

from .model import Agent, Door, MovingObstacle, Object, Obstacle, Robot, Scene, Workspace

__all__ = ["Agent", "Door", "MovingObstacle", "Object", "Obstacle", "Robot", "Scene", "Workspace"]
