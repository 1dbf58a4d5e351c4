"""The travel time of the lockstep first integral: ``t = ∫ √(R_c / (g Q)) dψ`` on every lane at once
(:mod:`.exact_lanes`), by a 21-point Kronrod rule checked by its embedded Gauss rule, and each half
from its own end where a lane needs it."""

from __future__ import annotations

import math
from functools import cache

import numpy as np

from .exact import half_time_nodes
from .spiral_integrals import Lanes, SpiralIntegrals

#: Nodes × lanes of a quadrature evaluated in one array at most: arrays of up to 100 kB stay in
#: cache (the integrand on 1000 lanes × 21 nodes took 0.53 ms in one array, 0.40 ms in two; the
#: travel time of the 1000-µ sweep was fastest from 11,000 to 14,000).
QUADRATURE_ELEMENTS = 12_000
#: A lane's travel time is the 21-point Kronrod rule's if its embedded 10-point Gauss rule agrees
#: to this, relative (the times are then good to 1.3e-11 on 17,000 random lanes: tests/test_exact_lanes.py).
QUADRATURE_TOLERANCE = 1e-11
#: The :func:`end_blend` of an end with ``r = 1e-2``: above it (and below 1), an end is slow.
SLOW_BLEND = 1.0 / (math.sqrt(1e-2) + math.sqrt(1.0 + 1e-2)) ** 2
#: The 21-point Kronrod rule on [-1, 1] from 0 up (every other node from the second is a Gauss node)
KRONROD_21_NODES = np.array([
    0.0, 0.148874338981631210884826001129720, 0.294392862701460198131126603103866,
    0.433395394129247190799265943165784, 0.562757134668604683339000099272694, 0.679409568299024406234327365114874,
    0.780817726586416897063717578345042, 0.865063366688984510732096688423493, 0.930157491355708226001207180059508,
    0.973906528517171720077964012084452, 0.995657163025808080735527280689003,
])  # fmt: skip


KRONROD_21_WEIGHTS = np.array([
    0.149445554002916905664936468389821, 0.147739104901338491374841515972068, 0.142775938577060080797094273138717,
    0.134709217311473325928054001771707, 0.123491976262065851077958109831074, 0.109387158802297641899210590325805,
    0.093125454583697605535065465083366, 0.075039674810919952767043140916190, 0.054755896574351996031381300244580,
    0.032558162307964727478818972459390, 0.011694638867371874278064396062192,
])  # fmt: skip


#: The embedded 10-point Gauss rule's weights, at the Kronrod nodes 1, 3, 5, 7 and 9
GAUSS_10_WEIGHTS = np.array([
    0.295524224714752870173892994651338, 0.269266719309996355091226921569469, 0.219086362515982043995534934228163,
    0.149451349150580593145776339657697, 0.066671344308688137593568809893332,
])  # fmt: skip


@cache
def kronrod_nodes():
    """The 21-point Gauss–Kronrod rule on [0, 1] (QUADPACK's qk21, Piessens et al. 1983): nodes as a
    column, and the weights of the Kronrod rule and of its embedded 10-point Gauss rule as two columns."""
    kronrod, gauss = np.zeros(21), np.zeros(21)
    kronrod[10:], kronrod[:10] = KRONROD_21_WEIGHTS, KRONROD_21_WEIGHTS[:0:-1]
    gauss[11::2], gauss[9::-2] = GAUSS_10_WEIGHTS, GAUSS_10_WEIGHTS
    nodes = np.concatenate((-KRONROD_21_NODES[:0:-1], KRONROD_21_NODES))
    return 0.5 * (nodes[:, None] + 1.0), 0.5 * np.stack((kronrod, gauss), axis=1)


def travel_time(lanes: SpiralIntegrals, psi_end, speed_end):
    """``t = ∫ √(R_c / (g Q)) dψ`` [s] from the release to ``psi_end``, where the speed is ``speed_end``.

    Three quadratures, each for the lanes the one before could not vouch for (its embedded
    10-point Gauss rule differs from its 21-point Kronrod rule by more than ``QUADRATURE_TOLERANCE``):
    the Kronrod rule over the whole travel (:func:`whole_time`; not for a slow start or arrival,
    :func:`slow`); over each half from its own end
    (:func:`half_time`), the second half as the motion run backwards from ``psi_end``
    (:meth:`SpiralIntegrals.reversed`), so that ``Q`` near a stop is not a difference of larger
    terms; and, for a slow start or arrival (near-singular), the oracle's 80 Gauss nodes a half.
    """
    backwards = lanes.reversed(psi_end, speed_end)
    start, end = end_blend(lanes, psi_end), end_blend(backwards, psi_end)
    kronrod, gauss = in_chunks(whole_time, kronrod_nodes(), lanes, psi_end, start, end)
    unsure = np.flatnonzero(~(np.abs(kronrod - gauss) <= QUADRATURE_TOLERANCE * kronrod) | slow(start) | slow(end))
    if unsure.size:  # each half from its own end, both ends' lanes in one array
        ends, half = lanes.take(unsure).joined(backwards.take(unsure)), np.tile(0.5 * psi_end[unsure], 2)
        halves, gauss = in_chunks(half_time, kronrod_nodes(), ends, half)
        still = np.flatnonzero(~(np.abs(halves - gauss) <= 0.5 * QUADRATURE_TOLERANCE * np.tile(kronrod[unsure], 2)))
        halves[still] = in_chunks(half_time, half_time_nodes(), ends.take(still), half[still])[0]
        kronrod[unsure] = halves[: unsure.size] + halves[unsure.size :]
    return kronrod


def in_chunks(quadrature, rule, *arguments):
    """``quadrature(*arguments, rule)`` in chunks of lanes of equal size, each of about
    ``QUADRATURE_ELEMENTS`` nodes × lanes at most, joined; the arguments are lanes or arrays over the lanes."""
    count = arguments[-1].size
    chunks = -(-count * rule[0].size // QUADRATURE_ELEMENTS)  # rounded up
    if chunks <= 1:
        return quadrature(*arguments, rule)
    size = -(-count // chunks)
    chunks = [slice(start, start + size) for start in range(0, count, size)]
    return np.concatenate(
        [
            quadrature(*(item.take(chunk) if isinstance(item, Lanes) else item[chunk] for item in arguments), rule)
            for chunk in chunks
        ],
        axis=-1,
    )


def end_blend(lanes: SpiralIntegrals, length):
    """``λ = 1 / (√r + √(1 + r))²``, ``r = Q0 / (Q0' L)``, for an interval of ``length`` [rad] from the release.

    ``ψ = L ((1 − λ) s + λ s²)`` makes ``√(Q0 + Q0' ψ)`` linear in ``s``. At a start from rest
    (or a stop) ``λ = 1``, the oracle's ``σ²`` that removes the inverse square root; on a slow
    start it removes the near-singularity too (``v0`` = 1 cm/s lost 1.5e-6 to a fixed ``σ²``);
    on a fast or decelerating start (``Q0' ≤ 0``) ``λ → 0``.
    """
    slope = lanes.release_centripetal_slope
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(slope > 0.0, lanes.release_term / (slope * length), np.inf)
    return 1.0 / (np.sqrt(ratio) + np.sqrt(1.0 + ratio)) ** 2


def time_integrand(lanes: SpiralIntegrals, psi):
    """``√(R_c / (g Q))`` [s] at ``psi`` [rad] past the release: ``dt/dψ``, with ``R_c = R_c0 e^{kψ}`` (3.5)."""
    return np.sqrt(np.exp(lanes.k * psi) * (lanes.release_radius / lanes.gravity) / lanes.at(psi).centripetal)


def whole_time(lanes: SpiralIntegrals, psi_end, start, end, rule):
    """The travel time [s] over ``[0, psi_end]`` by each quadrature of ``rule`` (as :func:`half_time`).

    ``ψ = ψ_end h(s)`` with the cubic ``h`` of ``h(0) = 0``, ``h(1) = 1``, ``h'(0) = 1 − λ0`` and
    ``h'(1) = 1 − λ1``, ``start`` and ``end`` the :func:`end_blend` of the release and of the end
    (of the motion run back from ``psi_end``). It removes an end's inverse square root at a start
    from rest or a stop (``λ = 1``) and has none to remove at a fast one (``λ → 0``), but not the
    near-singularity of a slow one (:func:`slow`), where the Kronrod and Gauss rules agree on a
    wrong time (by up to 4e-6): those lanes are left to :func:`half_time`.
    """
    nodes, weights = rule
    a, b = 1.0 - start, 1.0 - end
    linear, quadratic, cubic = psi_end * a, psi_end * (3.0 - 2.0 * a - b), psi_end * (a + b - 2.0)
    psi = ((cubic * nodes + quadratic) * nodes + linear) * nodes
    slope = ((3.0 * cubic) * nodes + 2.0 * quadratic) * nodes + linear
    return weighted_sums(weights, slope * time_integrand(lanes, psi))


def weighted_sums(weights, values):
    """``weights.T @ values`` (nodes × quadratures, nodes × lanes), each lane summed node by node in
    order, so that a lane's time does not depend on how many lanes share its batch (a matrix
    product's blocking, or a sum's pairwise order over one lane, changes its last bits)."""
    total = weights[0][:, None] * values[0]
    for row in range(1, len(weights)):
        total = total + weights[row][:, None] * values[row]
    return total


def slow(blend):
    """Whether an end whose :func:`end_blend` is ``blend`` is a slow start or arrival: ``Q0 > 0`` but
    ``r = Q0 / (Q0' L)`` below 1e-2, a near-singularity within 0.1 of the interval's end."""
    return (SLOW_BLEND < blend) & (blend < 1.0)


def half_time(lanes: SpiralIntegrals, length, rule):
    """``∫ √(R_c / (g Q)) dψ`` [s] over the first ``length`` [rad] past the lanes' release, by each
    quadrature of ``rule`` (nodes on [0, 1] and a column of weights per quadrature): one row each.
    ``ψ = L ((1 − λ) s + λ s²)``, ``λ`` the :func:`end_blend`.
    """
    nodes, weights = rule
    blend = end_blend(lanes, length)
    integrand = time_integrand(lanes, length * ((1.0 - blend) * nodes + blend * nodes * nodes))
    return length * weighted_sums(weights, ((1.0 - blend) + 2.0 * blend * nodes) * integrand)
