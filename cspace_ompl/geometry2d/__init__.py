"""Planar C-space geometry: Minkowski sums, C-obstacles, arm maps on the torus.

* :mod:`._polygon` -- validation and normal form of simple polygons, JSON files;
* :mod:`._minkowski` -- convex Minkowski sums (linear merge) and non-convex
  sums by convex decomposition;
* :mod:`._cobstacles` -- C-obstacles :math:`B \\oplus (-R_\\theta A)` of
  polygonal robots, translation and θ slices over SE(2);
* :mod:`._arm_grid` -- analytic C-space maps of planar n-R arms;
* :mod:`._urdf_grid` -- the same maps of planar URDF arms, checked by FCL;
* :mod:`._components` -- grids on the torus: cells, size limits, connected
  components with wrap-around, grid paths.

Figures live in :mod:`cspace_ompl.geometry2d.figures` (matplotlib, imported
lazily) and the ``cobs``, ``minkowski`` and ``slices`` CLI commands in
:mod:`cspace_ompl.cli.geometry2d`. shapely is only needed for the
Minkowski sum of non-convex polygons.
"""

from ._arm_grid import (
    ArmGrid,
    CircleObstacle,
    arm_cspace_grid,
    arm_in_collision,
    arm_is_valid,
    base_blocking_obstacles,
    joint_positions_from_angles,
)
from ._cobstacles import (
    SE2SliceGrid,
    cobstacle_pieces,
    cobstacle_slices,
    cobstacle_translation,
    points_in_convex_polygon,
    points_in_pieces,
    rotated_polygon,
    se2_in_collision,
    slice_index_from_theta,
)
from ._components import (
    MAX_GRID_CELLS,
    TorusComponents,
    can_reach,
    cell_from_config,
    check_grid_shape,
    config_from_cell,
    torus_components,
    torus_grid_path,
)
from ._minkowski import (
    PolygonWithHoles,
    convex_pieces_from_polygon,
    minkowski_pieces,
    minkowski_sum,
    minkowski_sum_convex,
    negated_polygon,
    triangles_from_polygon,
)
from ._polygon import (
    assert_polygon_equal,
    is_convex,
    polygon_from_json,
    polygon_from_vertices,
    rolled_to_lowest_vertex,
    signed_area,
)
from ._urdf_grid import (
    link_lengths_from_urdf,
    link_radius_from_urdf,
    urdf_arm_grid,
    urdf_disc_checker,
)

__all__ = [
    "MAX_GRID_CELLS",
    "ArmGrid",
    "CircleObstacle",
    "PolygonWithHoles",
    "SE2SliceGrid",
    "TorusComponents",
    "arm_cspace_grid",
    "arm_in_collision",
    "arm_is_valid",
    "assert_polygon_equal",
    "base_blocking_obstacles",
    "can_reach",
    "cell_from_config",
    "check_grid_shape",
    "cobstacle_pieces",
    "cobstacle_slices",
    "cobstacle_translation",
    "config_from_cell",
    "convex_pieces_from_polygon",
    "is_convex",
    "joint_positions_from_angles",
    "link_lengths_from_urdf",
    "link_radius_from_urdf",
    "minkowski_pieces",
    "minkowski_sum",
    "minkowski_sum_convex",
    "negated_polygon",
    "points_in_convex_polygon",
    "points_in_pieces",
    "polygon_from_json",
    "polygon_from_vertices",
    "rolled_to_lowest_vertex",
    "rotated_polygon",
    "se2_in_collision",
    "signed_area",
    "slice_index_from_theta",
    "torus_components",
    "torus_grid_path",
    "triangles_from_polygon",
    "urdf_arm_grid",
    "urdf_disc_checker",
]

from .._api_guard import guard_namespace

guard_namespace(globals(), __all__)  # a call that does not fit a signature -> InputError
