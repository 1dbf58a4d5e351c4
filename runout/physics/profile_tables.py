"""The first integral's tables of one profile reading (SPEC §3.1), shared by every lane on that ground.

On the ground, moving in the direction ``d = ±1`` with the curvature term (``e = dµ``; ``e = 0``
without it) and friction against the motion (``f = dµ``), ``W = v² e^{−2eβ}`` obeys

    dW/ds = 2g F(s),   F = e^{−2eβ} (sin β − f cos β),

in the arc length ``s`` whichever way the block goes (``κ ds = −dβ``; with ``d = −1`` the slope
seen is ``−β`` and ``ds = −dσ``): ``W(s) = W(s₀) + 2g [J(s) − J(s₀)]``, ``J = ∫ F ds``. Through a
concave corner of a polyline reading ``W`` is continuous (v² falls by ``e^{−2µΔβ}`` there, the
corner rule). ``J`` depends on the lane's µ through ``e^{−2eβ}`` only, and with
``β = β_c + h x``, ``x ∈ [−1, 1]`` over the ground's slopes,

    e^{−2eβ} = e^{−2eβ_c} [I₀(z) + 2 Σ_k I_k(z) T_k(x)],   z = −2eh,

(the Chebyshev series of an exponential: modified Bessel functions ``I_k``), so

    J(s) = Σ_k c_k(e) [P_k(s) − f Q_k(s)],   P_k = ∫ T_k(x) sin β ds,   Q_k = ∫ T_k(x) cos β ds:

``P_k`` and ``Q_k`` at the nodes of the reading are the tables, computed once per ground; a lane
needs its coefficients ``c_k`` (a few dozen numbers) and a look-up. Without the curvature term
``c = (1, 0, …)`` and ``v² = W`` (``J = z₀ − z − f (x − x₀)`` in effect).

Two readings: planes (:class:`~.polyline.PolylineGround`: nodes at the vertices, ``F`` constant
on each plane, everything linear in ``s``) and the smoothing spline (:class:`~.profile.SplineGround`:
nodes on its uniform grid in ``s``, Gauss–Legendre on each quintic piece).

A lane's numbers are the same, to the last bit, whatever other lanes share its batch (issue 22: a
sweep split among workers, cases run together): its count of terms is its own, the terms other
lanes need beyond it are zeros, and every sum over terms and every product takes them in an order
those zeros cannot change (:data:`VALUE_BLOCK`, :func:`by_lanes`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache, cached_property, lru_cache

import numpy as np
from scipy.optimize import brentq
from scipy.special import ive

#: Most Chebyshev terms kept in the tables (|z| up to about 10: µ h ≤ 5).
TERMS = 48
#: A term is dropped once its coefficient is below this, relative to the first.
TRUNCATION = 1e-17
#: Pieces of the spline's grid in one block: the unit the search for events walks by.
BLOCK = 64
#: Gauss–Legendre nodes per block for the travel time and the peaks.
BLOCK_NODES = 6
#: Chebyshev points at which a lane's ``e^{−2eβ}`` is sampled for its coefficients.
SAMPLES = TERMS
#: OpenBLAS multiplies on one thread below this many multiply-adds (its GEMM_MULTITHREAD_THRESHOLD × 65536).
ONE_THREAD = 4 * 65536
#: A lane's sums over its terms take the tables' values (``P_k`` and ``Q_k`` of each term, side by
#: side) in blocks of this many: OpenBLAS's dgemm kernel and numpy's einsum (AVX2, here) add a row's
#: values 8 at a time, and the rest of a partial 8 in another order. With a batch's count of terms
#: a multiple of half of it, the zeros after a lane's own terms (up to the count its batch's other
#: lanes need) are whole blocks that add nothing: a lane's sums are the same whatever its batch.
VALUE_BLOCK = 8
#: The count of a batch's terms is a multiple of this (its values fill whole blocks).
TERM_BLOCK = VALUE_BLOCK // 2
#: A product's rows go to OpenBLAS in blocks of a multiple of this many rows, the last filled with
#: zero rows: its Haswell kernel takes 4 rows at a time and sums a partial tile's in another order
#: (a single row is even another routine, a matrix-vector product).
ROW_TILE = 4
#: ... and its columns in a multiple of this many (the kernel takes 8 at a time), zero columns after the table's.
COLUMN_TILE = 8


def _rounded_up(count: int, multiple: int) -> int:
    return -(-count // multiple) * multiple


def _zeros_after(array, axis: int, multiple: int) -> np.ndarray:
    """``array`` with zeros after it along ``axis`` up to a multiple of ``multiple``."""
    missing = _rounded_up(array.shape[axis], multiple) - array.shape[axis]
    if not missing:
        return array
    shape = list(array.shape)
    shape[axis] = missing
    return np.concatenate((array, np.zeros(shape)), axis=axis)


def by_lanes(lanes, table) -> np.ndarray:
    """The product ``lanes @ table`` (a row per lane) in blocks small enough for OpenBLAS to multiply
    on one thread (on a busy machine its threads wait for each other: a product of 1000 lanes took
    ten times longer on two; and the threads' shares of the rows are not whole tiles), each row the
    same whatever the other rows: the blocks are whole tiles (:data:`ROW_TILE`, :data:`COLUMN_TILE`).
    ``lanes`` has a multiple of :data:`VALUE_BLOCK` columns."""
    count, values = lanes.shape
    columns = table.shape[1]
    table = _zeros_after(table, 1, COLUMN_TILE)
    width = table.shape[1]
    chunk = min(width, max(COLUMN_TILE, ONE_THREAD // (values * ROW_TILE) // COLUMN_TILE * COLUMN_TILE))
    rows = max(ROW_TILE, ONE_THREAD // (values * chunk) // ROW_TILE * ROW_TILE)
    product = np.empty((_rounded_up(count, ROW_TILE), width))
    for first in range(0, count, rows):
        block = _zeros_after(lanes[first : first + rows], 0, ROW_TILE)
        for left in range(0, width, chunk):
            np.matmul(
                block, table[:, left : left + chunk], out=product[first : first + block.shape[0], left : left + chunk]
            )
    return product[:count, :columns]


def interleaved(P, Q, terms: int) -> np.ndarray:
    """The first ``terms`` rows of ``P`` and ``Q`` interleaved, ``P_0, Q_0, P_1, …``: (2 terms, columns),
    so that a lane's zero weights past its own terms all come last."""
    return np.stack((P[:terms], Q[:terms]), axis=1).reshape(2 * terms, -1)


@cache
def _enough_terms_below() -> np.ndarray:
    """``z_k`` for ``k = 1 … TERMS − 1``: ``k`` terms suffice below it (``I_k(z) / I_0(z) < TRUNCATION``;
    the ratio rises with ``z``), so that a lane's count of terms is one look-up."""

    def excess(z, k):
        return ive(k, z) / ive(0, z) - TRUNCATION

    return np.array([brentq(excess, 1e-300, 1e3, args=(k,), xtol=1e-300) for k in range(1, TERMS)])


@cache
def _chebyshev_transform() -> tuple[np.ndarray, np.ndarray]:
    """The Chebyshev points ``x_j = cos(π (j + ½) / SAMPLES)`` and the matrix (TERMS, SAMPLES) taking
    a function's values there to its Chebyshev coefficients."""
    angles = np.pi * (np.arange(SAMPLES) + 0.5) / SAMPLES
    transform = 2.0 / SAMPLES * np.cos(np.arange(TERMS)[:, None] * angles)
    transform[0] *= 0.5
    return np.cos(angles), transform


@cache
def legendre(count: int):
    """Gauss–Legendre nodes and weights on [0, 1]."""
    nodes, weights = np.polynomial.legendre.leggauss(count)
    return 0.5 * (nodes + 1.0), 0.5 * weights


def chebyshev(x, terms: int) -> np.ndarray:
    """``T_k(x)`` for ``k = 0 … terms − 1``, stacked on a first axis."""
    x = np.asarray(x, dtype=float)
    values = np.empty((terms, *x.shape))
    values[0] = 1.0
    if terms > 1:
        values[1] = x
    for k in range(2, terms):
        values[k] = 2.0 * x * values[k - 1] - values[k - 2]
    return values


@dataclass(frozen=True, eq=False)
class GroundTable:
    """The tables of one ground (module docstring); ``planes`` for a polyline reading."""

    ground: object
    planes: bool
    nodes: np.ndarray  #: arc lengths of the nodes [m]
    P: np.ndarray  #: (TERMS, nodes): ∫₀^s T_k(x) sin β ds
    Q: np.ndarray  #: (TERMS, nodes): ∫₀^s T_k(x) cos β ds
    centre: float  #: β_c [rad]
    half: float  #: h [rad]
    slopes: np.ndarray  #: planes: β of each piece; spline: β at the nodes
    curvatures: np.ndarray  #: spline: κ at the nodes [1/m]; planes: zeros
    # the spline's blocks (BLOCK pieces each) and their Gauss nodes; empty for planes
    edges: np.ndarray  #: node index of each block edge
    beta_low: np.ndarray  #: per block: the lowest β
    beta_high: np.ndarray  #: per block: the highest β
    convex: np.ndarray  #: per block: the largest −κ (0 where concave throughout) [1/m]
    cos_low: np.ndarray  #: per block: the lowest cos β
    fixed: np.ndarray  #: (blocks, BLOCK_NODES): arc lengths of the blocks' Gauss nodes
    fixed_weights: np.ndarray  #: (blocks, BLOCK_NODES): their weights [m]
    fixed_P: np.ndarray  #: (TERMS, blocks × BLOCK_NODES)
    fixed_Q: np.ndarray
    fixed_slopes: np.ndarray  #: (blocks × BLOCK_NODES,)
    fixed_curvatures: np.ndarray
    middle_slopes: np.ndarray  #: spline: β at the middle of each piece
    middle_curvatures: np.ndarray  #: spline: κ there
    by_terms: dict = field(default_factory=dict, repr=False)  #: :meth:`rows` by their count of terms, once asked

    @property
    def step(self) -> float:
        """The spline's grid step [m]."""
        return float(self.nodes[1] - self.nodes[0])

    # --- the lanes' coefficients ------------------------------------------------------------

    def term_counts(self, e) -> np.ndarray:
        """Terms each lane needs for its exponent coefficient ``e``, from its own ``e`` alone."""
        z = 2.0 * np.abs(e) * self.half
        counts = 1 + np.searchsorted(_enough_terms_below(), z, side="right")
        if np.any(counts >= TERMS):
            raise ValueError(
                f"--method exact: the friction coefficient is too large for the first integral's expansion on"
                f" this ground (2µh = {float(np.max(z)):.3g}): use the integrator"
            )
        return counts

    def coefficients(self, e) -> np.ndarray:
        """``c_k(e)`` of each lane, (lanes, terms): the Chebyshev series of ``e^{−2eβ}`` (the module
        docstring's Bessel functions) by the discrete cosine transform of its values at ``SAMPLES``
        Chebyshev points, to about 1e-15 of ``c₀`` (the aliased terms are below the truncation);
        ``(1, 0, …)`` without the curvature term. A lane's terms past its own count are 0, and the
        batch's count is the most any lane needs, rounded up to a multiple of :data:`TERM_BLOCK`."""
        e = np.asarray(e, dtype=float)
        counts = self.term_counts(e)
        terms = _rounded_up(int(np.max(counts, initial=1)), TERM_BLOCK)
        points, transform = _chebyshev_transform()
        values = np.exp(-2.0 * e[:, None] * (self.centre + self.half * points))
        c = by_lanes(values, transform[:terms].T)
        c[np.arange(terms) >= counts[:, None]] = 0.0
        c[e == 0.0] = np.eye(1, terms)
        return c

    @staticmethod
    def weights(c, f) -> np.ndarray:
        """Each lane's weights of the tables' rows (:func:`interleaved`), ``c_k`` and ``−f c_k`` of each
        term side by side: (lanes, 2 terms)."""
        return np.stack((c, -f[:, None] * c), axis=-1).reshape(c.shape[0], -1)

    # --- J ------------------------------------------------------------------------------------

    def rows(self, terms: int) -> np.ndarray:
        """``P`` and ``Q`` node by node, their first ``terms`` :func:`interleaved`, (nodes, 2 terms): a
        lane's look-up is one contiguous row, ``J`` its dot product with the lane's :meth:`weights`."""
        if terms not in self.by_terms:
            self.by_terms[terms] = np.ascontiguousarray(interleaved(self.P, self.Q, terms).T)
        return self.by_terms[terms]

    def at_nodes(self, weights, index):
        """``J`` of each lane at node ``index`` (per lane: (lanes,) or (lanes, m))."""
        rows = self.rows(weights.shape[1] // 2)[np.asarray(index)]
        return np.einsum("lk,lk->l" if rows.ndim == 2 else "lmk,lk->lm", rows, weights)

    def at_shared_nodes(self, weights, index, group):
        """:meth:`at_nodes` where the lanes of one ``group`` (a value per lane) share their nodes ``index``
        (lanes, m): a product per group with its nodes' rows, no row of the tables gathered per lane."""
        rows = self.rows(weights.shape[1] // 2)
        J = np.empty(index.shape)
        for member in np.unique(group):
            lanes = np.flatnonzero(group == member)
            J[lanes] = by_lanes(weights[lanes], np.ascontiguousarray(rows[index[lanes[0]]].T))
        return J

    def at_piece_ends(self, weights, piece):
        """``J`` of each lane at both ends of its ``piece`` ((lanes,) or (lanes, m)): (…, 2)."""
        rows = self.rows(weights.shape[1] // 2)
        ends = np.lib.stride_tricks.sliding_window_view(rows, 2, axis=0).swapaxes(1, 2)  # (pieces, 2, 2 terms)
        return np.einsum("lik,lk->li" if np.ndim(piece) == 1 else "lmik,lk->lmi", ends[piece], weights)

    def on_grid(self, weights, P, Q):
        """``J`` of each lane at a table's columns shared by all lanes: (lanes, columns)."""
        return by_lanes(weights, interleaved(P, Q, weights.shape[1] // 2))

    def integrand(self, e, f, slope):
        """``F = e^{−2eβ} (sin β − f cos β)``, broadcast."""
        return np.exp(-2.0 * e * slope) * (np.sin(slope) - f * np.cos(slope))

    @cached_property
    def _sines(self) -> tuple[np.ndarray, np.ndarray]:
        return np.sin(self.slopes), np.cos(self.slopes)

    def integrand_at(self, e, f, index):
        """:meth:`integrand` at the slopes ``self.slopes[index]`` (of a node, or a plane), broadcast."""
        sin, cos = self._sines
        return np.exp(-2.0 * e * self.slopes[index]) * (sin[index] - f * cos[index])

    def piece(self, s):
        """The piece of each ``s``."""
        if self.planes:
            return np.clip(np.searchsorted(self.nodes, s, side="right") - 1, 0, self.nodes.size - 2)
        return np.clip(np.floor(np.asarray(s) / self.step).astype(np.intp), 0, self.nodes.size - 2)

    def J(self, weights, e, f, s, exact: bool = True):
        """``J`` at arc lengths ``s`` ((lanes,) or (lanes, m)) of the lanes of :meth:`weights`: the node
        below, and the part of its piece up to ``s``: exact on a plane; on the spline by 8-point
        Gauss–Legendre (``exact``), or the cubic Hermite interpolant of J and F at the piece's ends
        (to about 1e-12)."""
        s = np.asarray(s, dtype=float)
        j = self.piece(s)
        e2, f2 = (e, f) if s.ndim == 1 else (e[:, None], f[:, None])
        if self.planes:
            return self.at_nodes(weights, j) + self.integrand_at(e2, f2, j) * (s - self.nodes[j])
        left = self.nodes[j]
        if exact:
            x, w = legendre(8)
            points = left[..., None] + (s - left)[..., None] * x
            slope = self.quintic(points)
            integral = (s - left) * np.sum(w * self.integrand(e2[..., None], f2[..., None], slope), axis=-1)
            return self.at_nodes(weights, j) + integral
        fa, fb = self.integrand_at(e2, f2, j), self.integrand_at(e2, f2, j + 1)
        return self.hermite(self.at_piece_ends(weights, j), fa, fb, (s - left) / self.step)

    def hermite(self, ends, fa, fb, t):
        """The cubic Hermite interpolant of ``J`` on a piece of the spline's grid from ``J`` at its ends
        (…, 2) and ``F`` there, at ``t`` ∈ [0, 1] across it."""
        base, top = ends[..., 0], ends[..., 1]
        u = 1.0 - t
        return base + t * t * (3.0 - 2.0 * t) * (top - base) + self.step * t * u * (u * fa - t * fb)

    def quintic(self, s):
        """β at arc lengths ``s`` on the spline."""
        return self.ground.slope_quintic(s)

    def geometry(self, s):
        """β and κ at arc lengths ``s`` on the spline."""
        slope, rate = self.ground.slope_quintic.with_derivative(s)
        return slope, -rate


@lru_cache(maxsize=8)
def table_of(ground) -> GroundTable:
    """The tables of ``ground`` (a polyline or a spline reading), built once."""
    return _planes(ground) if ground.reading == "polyline" else _spline(ground)


def _scale(slopes) -> tuple[float, float]:
    low, high = float(np.min(slopes)), float(np.max(slopes))
    return 0.5 * (low + high), max(0.5 * (high - low), 1e-3)


def _cumulative(values) -> np.ndarray:
    return np.concatenate((np.zeros((values.shape[0], 1)), np.cumsum(values, axis=1)), axis=1)


def _planes(ground) -> GroundTable:
    nodes, slopes = ground.arc, ground.plane_slopes
    centre, half = _scale(slopes)
    lengths = np.diff(nodes)
    T = chebyshev((slopes - centre) / half, TERMS)
    empty = np.empty(0)
    return GroundTable(
        ground, True, nodes, _cumulative(T * np.sin(slopes) * lengths), _cumulative(T * np.cos(slopes) * lengths),
        centre, half, slopes, np.zeros(nodes.size), np.empty(0, dtype=np.intp), empty, empty, empty, empty,
        np.empty((0, BLOCK_NODES)), np.empty((0, BLOCK_NODES)), np.empty((TERMS, 0)), np.empty((TERMS, 0)),
        empty, empty, empty, empty,
    )  # fmt: skip


def _spline(ground) -> GroundTable:
    quintic = ground.slope_quintic
    pieces = quintic.coefficients.shape[1]
    step = quintic.step
    nodes = step * np.arange(pieces + 1)
    x, w = legendre(8)
    points = nodes[:-1, None] + step * x
    slope_points = quintic(points)
    slope_nodes, rate_nodes = quintic.with_derivative(nodes)
    everywhere = np.concatenate((slope_points.ravel(), slope_nodes))
    centre, half = _scale(everywhere)
    T = chebyshev(np.clip((slope_points - centre) / half, -1.0, 1.0), TERMS)
    P = _cumulative(step * np.sum(w * T * np.sin(slope_points), axis=-1))
    Q = _cumulative(step * np.sum(w * T * np.cos(slope_points), axis=-1))
    edges = np.unique(np.append(np.arange(0, pieces, BLOCK), pieces))
    # block statistics from a fine sampling (the Gauss points and the nodes), with a margin
    _, curvature_points = quintic.with_derivative(points)
    curvature_points = -curvature_points
    owner = np.searchsorted(edges, np.arange(pieces), side="right") - 1
    blocks = edges.size - 1
    beta_low, beta_high = np.full(blocks, np.inf), np.full(blocks, -np.inf)
    convex = np.zeros(blocks)
    np.minimum.at(beta_low, owner, slope_points.min(axis=1))
    np.maximum.at(beta_high, owner, slope_points.max(axis=1))
    np.maximum.at(convex, owner, np.maximum(-curvature_points, 0.0).max(axis=1))
    for block in range(blocks):  # the nodes too
        own = slope_nodes[edges[block] : edges[block + 1] + 1]
        beta_low[block] = min(beta_low[block], own.min())
        beta_high[block] = max(beta_high[block], own.max())
        convex[block] = max(convex[block], float(np.max(rate_nodes[edges[block] : edges[block + 1] + 1], initial=0.0)))
    spread = beta_high - beta_low
    beta_low, beta_high = beta_low - 0.1 * spread - 1e-9, beta_high + 0.1 * spread + 1e-9  # the margin
    convex = np.where(convex > 0.0, 1.1 * convex + 1e-12, 0.0)
    cos_low = np.minimum(np.cos(beta_low), np.cos(beta_high))
    # the blocks' Gauss nodes, and the tables there (from the node below, Gauss on the part of its piece)
    gx, gw = legendre(BLOCK_NODES)
    start, width = nodes[edges[:-1]], nodes[edges[1:]] - nodes[edges[:-1]]
    fixed = start[:, None] + width[:, None] * gx
    below = np.clip(np.floor(fixed / step).astype(np.intp), 0, pieces - 1)
    part = fixed - nodes[below]
    inner = nodes[below][..., None] + part[..., None] * x
    slope_inner = quintic(inner)
    T_inner = chebyshev(np.clip((slope_inner - centre) / half, -1.0, 1.0), TERMS)
    fixed_P = P[:, below] + part * np.sum(w * T_inner * np.sin(slope_inner), axis=-1)
    fixed_Q = Q[:, below] + part * np.sum(w * T_inner * np.cos(slope_inner), axis=-1)
    fixed_slopes, fixed_rates = quintic.with_derivative(fixed.ravel())
    middle_slopes, middle_rates = quintic.with_derivative(nodes[:-1] + 0.5 * step)
    return GroundTable(
        ground, False, nodes, P, Q, centre, half, slope_nodes, -rate_nodes, edges, beta_low, beta_high, convex,
        cos_low, fixed, width[:, None] * gw, fixed_P.reshape(TERMS, -1), fixed_Q.reshape(TERMS, -1),
        fixed_slopes, -fixed_rates, middle_slopes, -middle_rates,
    )  # fmt: skip
