"""Reference maths of configuration-space manifolds, in numpy, independent of OMPL.

One private module per manifold, re-exported here:

========== ===========================================================
module     manifold
========== ===========================================================
_euclidean Rⁿ with box bounds, and the bounded interval I
_circle    the circle S¹ and the torus Tⁿ
_se2       SE(2) = R² ⋊ S¹
_so3       SO(3), unit quaternions (x, y, z, w)
_se3       SE(3) = R³ ⋊ SO(3)
_naive     naive twins (angles as reals in [0, 2π))
_neighbors nearest neighbours under these metrics
========== ===========================================================

Every function takes one configuration of shape (d,) or a batch (N, d), accepts
any finite real angle, and raises :class:`~cspace_ompl.errors.InputError` on
NaN, infinity or wrong shapes.
"""

from ._circle import (
    angle_difference,
    circle_distance,
    circle_interpolate,
    random_angles,
    signed_arc,
    torus_distance,
    torus_interpolate,
    torus_max_extent,
    unwrap_angles,
    wrap,
    wrap_angle,
)
from ._euclidean import (
    check_box_bounds,
    clip_to_box,
    euclidean_distance,
    euclidean_interpolate,
    in_box,
    random_in_box,
)
from ._naive import (
    naive_angle,
    naive_circle_distance,
    naive_circle_interpolate,
    naive_torus_distance,
)
from ._neighbors import ChordKDTree, TorusKDTree, chord_embedding, knn_brute_force
from ._se2 import (
    DEFAULT_SE2_WEIGHT,
    matrix_from_se2,
    random_se2,
    se2_compose,
    se2_distance,
    se2_from_matrix,
    se2_interpolate,
    se2_inverse,
)
from ._se3 import (
    DEFAULT_SE3_WEIGHT,
    matrix_from_se3,
    random_se3,
    se3_compose,
    se3_distance,
    se3_from_matrix,
    se3_interpolate,
    se3_inverse,
)
from ._so3 import (
    OMPL_SO3_ZERO_BAND,
    euler_from_quaternion,
    euler_lerp,
    matrix_from_quaternion,
    ompl_so3_distance,
    quaternion_canonical,
    quaternion_conjugate,
    quaternion_from_euler,
    quaternion_from_matrix,
    quaternion_multiply,
    quaternion_normalize,
    quaternion_slerp,
    random_quaternions,
    rotation_angle,
)

__all__ = [
    "DEFAULT_SE2_WEIGHT",
    "DEFAULT_SE3_WEIGHT",
    "OMPL_SO3_ZERO_BAND",
    "ChordKDTree",
    "TorusKDTree",
    "angle_difference",
    "check_box_bounds",
    "chord_embedding",
    "circle_distance",
    "circle_interpolate",
    "clip_to_box",
    "euclidean_distance",
    "euclidean_interpolate",
    "euler_from_quaternion",
    "euler_lerp",
    "in_box",
    "knn_brute_force",
    "matrix_from_quaternion",
    "matrix_from_se2",
    "matrix_from_se3",
    "naive_angle",
    "naive_circle_distance",
    "naive_circle_interpolate",
    "naive_torus_distance",
    "ompl_so3_distance",
    "quaternion_canonical",
    "quaternion_conjugate",
    "quaternion_from_euler",
    "quaternion_from_matrix",
    "quaternion_multiply",
    "quaternion_normalize",
    "quaternion_slerp",
    "random_angles",
    "random_in_box",
    "random_quaternions",
    "random_se2",
    "random_se3",
    "rotation_angle",
    "se2_compose",
    "se2_distance",
    "se2_from_matrix",
    "se2_interpolate",
    "se2_inverse",
    "se3_compose",
    "se3_distance",
    "se3_from_matrix",
    "se3_interpolate",
    "se3_inverse",
    "signed_arc",
    "torus_distance",
    "torus_interpolate",
    "torus_max_extent",
    "unwrap_angles",
    "wrap",
    "wrap_angle",
]

from .._api_guard import guard_namespace

guard_namespace(globals(), __all__)  # a call that does not fit a signature -> InputError
