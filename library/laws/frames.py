"""Frames and vectors of the bent-axis unit (the seed's section 1.2, Eq. 6-9).

The fixed frame O (Oxyz: z the shaft axis) and the rotated frame O' (Ox'y'z': z' the
cylinder-block axis) differ by the bent-axis angle about x (Eq. 6, O -> O'; Eq. 7 is its
transpose). Every 3D port of the library is in O'; a body that needs O (gravity, the shaft's
equilibrium, absolute accelerations) rotates with ``R_unit_O_to_Oprime`` and nothing else
writes a rotation matrix. The piston frame P (Eq. 8-9: rotations delta_i about x', lambda_i
about y') is only needed through its z axis, the piston axis z_P; ``piston_axis_angles``
recovers delta_i, lambda_i from it (the third column of Eq. 9).

Vectors are (1, 3) rows and sets of vectors (one per piston) (n, 3) matrices:
``cross_rows`` (row-wise cross product), ``rows_times`` (rows scaled by a column),
``pitch_circle_points`` (points of a pitch circle in the angle convention of Eq. 10) and
``radial_direction`` (the unit vector of that convention).
"""
from __future__ import annotations

import casadi as ca


def R_O_to_Oprime(beta):
    """Seed Eq. (6): rotation by beta about x, from the fixed frame O to the rotated O'
    (Eq. 7, O' -> O, is its transpose ``.T``)."""
    c, s = ca.cos(beta), ca.sin(beta)
    return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, s), ca.horzcat(0, -s, c))


def R_unit_O_to_Oprime(beta):
    """Rotation O -> O' of a unit whose bent-axis angle is given as its magnitude beta > 0 (the
    library's convention, ``ChamberSet``, ``bent_axis_stroke``): the seed's Eq. (6) evaluated
    at its signed angle beta_seed = -beta (the seed's Fig. 2 rotation is negative). With it,
    Eq. (10) places piston i at inner dead centre at theta_i = 0, as Eq. (12) does."""
    return R_O_to_Oprime(-beta)


def piston_axis_angles(z_P):
    """delta_i, lambda_i of Eq. (8)-(9) from the unit piston axis z_P (rows, in O'): the third
    column of R_P->O' (Eq. 9) is (sin lam cos delta, sin delta, cos lam cos delta), so
    delta = asin(z_P,y'), lambda = atan2(z_P,x', z_P,z')."""
    return ca.asin(z_P[:, 1]), ca.atan2(z_P[:, 0], z_P[:, 2])


def cross_rows(a, b):
    """Row-wise cross product of (n, 3) SX matrices (one row per piston)."""
    return ca.horzcat(a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                      a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                      a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])


def rows_times(c, M):
    """Scale the rows of an (n, k) matrix M by the (n, 1) column c (CasADi does not broadcast
    a column against a matrix)."""
    return ca.repmat(c, 1, M.shape[1]) * M


def pitch_circle_points(R, theta, z):
    """Points on a pitch circle of radius R in the plane z' = z, at the angles theta (an (n, 1)
    column) in the convention of Eq. (10): (-R sin theta, R cos theta, z) (rows). The block's
    contact points B_i and the centres of its pressure areas rotate on such circles."""
    return ca.horzcat(-R * ca.sin(theta), R * ca.cos(theta), z + 0 * theta)


def radial_direction(psi):
    """Unit vector (1, 3) at the angle psi in the convention of Eq. (10) (the direction of
    ``pitch_circle_points``): (-sin psi, cos psi, 0). The bisectors of the valve-plate regions
    and the tilt direction of the block (Eq. 28) are written with it."""
    return ca.horzcat(-ca.sin(psi), ca.cos(psi), 0)
