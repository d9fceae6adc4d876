"""Collision checking with FCL: shapes, the static world, and the robot checker."""

from ._acm_tool import AUTO_SAMPLES, PairStatistics, auto_disabled_pairs, sample_collision_pairs
from ._checker import DEFAULT_RESOLUTION, RobotChecker, bisection_order
from ._cloud import OctoMap, PointCloud, self_filter, voxel_downsample
from ._shapes import Shape, load_mesh, shape_from_geometry, shape_from_primitive
from ._surface_sample import surface_points
from ._world import Obstacle, World, WorldBusyError

__all__ = [
    "AUTO_SAMPLES",
    "DEFAULT_RESOLUTION",
    "Obstacle",
    "OctoMap",
    "PairStatistics",
    "PointCloud",
    "RobotChecker",
    "Shape",
    "World",
    "WorldBusyError",
    "auto_disabled_pairs",
    "bisection_order",
    "load_mesh",
    "sample_collision_pairs",
    "self_filter",
    "shape_from_geometry",
    "shape_from_primitive",
    "surface_points",
    "voxel_downsample",
]

from .._api_guard import guard_namespace

guard_namespace(globals(), __all__)  # a call that does not fit a signature -> InputError
