"""
The fast path of the Newton-Euler recursion: straight-line code generated per leg.

Pure Python and numpy, no ROS. The recursion of :mod:`hubo_dynamics.rnea`, written once on
component tuples (a vector is a tuple of three (N,) arrays or floats (x, y, z)) with the leg's
constant matrices in a sparse form that multiplies only their non-zero entries, so the 0/+-90
deg alphas of the DH table cost no multiplications (:func:`_recursion`). :func:`compile_kernel`
traces that recursion once with symbolic scalars and ``exec``-s the resulting straight-line
function: no Python loops, no zero products, the same code for one sample on floats
(``rnea_fast``) and for N samples on (N,) arrays (``rnea_batch``).

Frames and units are those of :mod:`hubo_dynamics.rnea`.
"""

import collections
import re

import numpy as np


def _sparse(M):
    """Return constant M (3, 3) as rows of (column, coefficient) pairs of its non-zero entries."""
    return tuple(tuple((j, float(m)) for j, m in enumerate(row) if m != 0.0)
                 for row in np.asarray(M, dtype=float))


def _skew(p):
    """Return the matrix (3, 3) of ``p x``."""
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def sparse_constants(R_alpha, P, com, inertia, mass, foot_theta):
    """
    Fold one leg's constants into the sparse form of :func:`_recursion`.

    ``R_alpha`` (7, 3, 3), ``P`` (7, 3) [m] per DH row; ``com`` (6, 3) [m], ``inertia``
    (6, 3, 3) [kg m^2], ``mass`` (6,) [kg] per link (the fields of ``LegDynamics``);
    ``foot_theta`` [rad] = theta_offset of the fixed foot-tip row 7.
    """
    rows = tuple((_sparse(R.T), _sparse(R), _sparse(-_skew(p)),
                  _sparse(_skew(p))) for R, p in zip(R_alpha, P))
    links = tuple((_sparse(-_skew(c)), _sparse(_skew(c)), _sparse(inertia_c),
                   float(m)) for c, inertia_c, m in zip(com, inertia, mass))
    return rows, links, (float(np.cos(foot_theta)), float(np.sin(foot_theta)))


def _const_matvec(M, v):
    """Multiply sparse constant ``M`` (:func:`_sparse`) and v (3 arrays or floats)."""
    out = []
    for row in M:
        acc = None
        for j, m in row:
            term = v[j] if m == 1.0 else (-v[j] if m == -1.0 else m * v[j])
            acc = term if acc is None else acc + term
        out.append(0.0 if acc is None else acc)
    return tuple(out)


def _cross_v(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _cross_const(a, p):
    """Return a x p for a vector a and a constant p given as the sparse matrix of (-p)x."""
    return _const_matvec(p, a)


def _const_cross(p, a):
    """Return p x a for a constant p given as the sparse matrix of (p)x and a vector a."""
    return _const_matvec(p, a)


def _add(*vectors):
    return tuple(sum(parts[1:], parts[0]) for parts in zip(*vectors))


def _rz_t(c, s, v):
    """Return RotZ(theta)^T v with c = cos(theta), s = sin(theta) (N,)."""
    return (c * v[0] + s * v[1], c * v[1] - s * v[0], v[2])


def _rz(c, s, v):
    """Return RotZ(theta) v."""
    return (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


def _recursion(sparse, cos_t, sin_t, qd_t, qdd_t, g):
    """
    Outward and inward passes on component tuples; returns the 6 torques (arrays or floats).

    ``sparse`` holds, per DH row k: (RotX(alpha_k)^T, RotX(alpha_k), -[P_k]x, [P_k]x) and per
    link: (-[Pc]x, [Pc]x, inertia, mass), all as :func:`_sparse` matrices; plus the foot-tip
    row's (cos, sin) of theta_offset_7 (:func:`sparse_constants`).
    """
    rows, links, (c7, s7) = sparse
    n_links = len(links)
    w, wd, vd = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, g)
    forces, moments = [], []
    for i in range(n_links):  # outward: links 1..6
        c, s = cos_t[i], sin_t[i]
        RtA, _, P, _ = rows[i]
        acc = _add(_cross_const(wd, P), _cross_v(w, _cross_const(w, P)), vd)  # frame i
        vd = _rz_t(c, s, _const_matvec(RtA, acc))
        w_rot = _rz_t(c, s, _const_matvec(RtA, w))
        wd_rot = _rz_t(c, s, _const_matvec(RtA, wd))
        # (R^T w_i) x (qd Z) = qd (w_rot_y, -w_rot_x, 0)
        wd = (wd_rot[0] + w_rot[1] * qd_t[i], wd_rot[1] - w_rot[0] * qd_t[i],
              wd_rot[2] + qdd_t[i])
        w = (w_rot[0], w_rot[1], w_rot[2] + qd_t[i])
        pc, _, inertia, m = links[i]
        vdc = _add(_cross_const(wd, pc), _cross_v(w, _cross_const(w, pc)), vd)
        forces.append(tuple(m * x for x in vdc))
        moments.append(_add(_const_matvec(inertia, wd),
                            _cross_v(w, _const_matvec(inertia, w))))

    f, n = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)  # 7f_7 = 7n_7 = 0
    tau = [0.0] * n_links
    for i in range(n_links - 1, -1, -1):  # inward: links 6..1
        c, s = (c7, s7) if i == n_links - 1 else (cos_t[i + 1], sin_t[i + 1])
        _, RA, _, P_next = rows[i + 1]
        Rf = _const_matvec(RA, _rz(c, s, f))
        Rn = _const_matvec(RA, _rz(c, s, n))
        F = forces[i]
        n = _add(moments[i], Rn, _const_cross(links[i][1], F), _const_cross(P_next, Rf))
        f = _add(Rf, F)
        tau[i] = n[2]
    return tau


class _Sym:
    """
    A scalar traced through :func:`_recursion` to write its straight-line code.

    Every operation on a ``_Sym`` appends one assignment to ``lines`` and returns the new
    temporary. Operations with the constants 0, 1 and -1 are folded (exact for finite inputs),
    so the sparse DH constants cost nothing in the generated code.
    """

    __slots__ = ('name', 'lines')

    def __init__(self, name, lines):
        self.name, self.lines = name, lines

    def _emit(self, expr):
        name = f't{len(self.lines)}'
        self.lines.append(f'    {name} = {expr}')
        return _Sym(name, self.lines)

    @staticmethod
    def ref(x):
        """Source text of a traced value or a constant."""
        return x.name if isinstance(x, _Sym) else repr(float(x))

    def __add__(self, other):
        if not isinstance(other, _Sym) and other == 0.0:
            return self
        return self._emit(f'{self.name} + {_Sym.ref(other)}')

    __radd__ = __add__

    def __sub__(self, other):
        if not isinstance(other, _Sym) and other == 0.0:
            return self
        return self._emit(f'{self.name} - {_Sym.ref(other)}')

    def __rsub__(self, other):
        if other == 0.0:
            return -self
        return self._emit(f'{_Sym.ref(other)} - {self.name}')

    def __mul__(self, other):
        if not isinstance(other, _Sym):
            if other == 0.0:
                return 0.0
            if other == 1.0:
                return self
            if other == -1.0:
                return -self
        return self._emit(f'{self.name} * {_Sym.ref(other)}')

    __rmul__ = __mul__

    def __neg__(self):
        return self._emit(f'-{self.name}')


_ATOM = re.compile(r'[\w.]+')            # a name or a non-negative constant
_TEMP = re.compile(r'\bt\d+\b')
_MAX_INLINE_TEXT = 400                   # characters: nesting far below the parser's limit


def _inline_single_use(lines, returned):
    """
    Rewrite traced ``lines`` with each temporary used once written into its one use.

    Every traced line is ``tN = a op b`` or ``tN = -a`` (names or constants). The same operations
    on the same operands, in the same tree, with parentheses: results bit for bit the same. Of
    ``-b`` written into a sum, the exact IEEE identities ``a + (-b) = a - b``,
    ``a - (-b) = a + b`` and ``-(-b) = b`` drop the negation. A temporary in ``returned`` (the
    torques) stays an assignment. Python runs such expressions faster than one statement per
    operation (bench/dynamics: the kernel per leg).
    """
    uses = collections.Counter(_TEMP.findall(' '.join(line.split(' = ', 1)[1] for line in lines)))
    uses.update({name: 2 for name in returned if _TEMP.fullmatch(name)})
    pending = {}                         # temporary -> (text, the operand it negates or None)

    def operand(token):
        return pending.pop(token) if token in pending else (token, None)

    def atom(text):
        return text if _ATOM.fullmatch(text) else f'({text})'

    out = []
    for line in lines:
        name, expr = line.strip().split(' = ', 1)
        if ' ' not in expr and expr.startswith('-'):       # -a
            text, negated = operand(expr[1:])
            if negated is not None:
                value = (negated, None)
            elif _ATOM.fullmatch(text):
                value = ('-' + text, text)
            else:
                value = (f'-({text})', None)
        else:                                              # a op b
            a, op, b = expr.split(' ')
            (text_a, neg_a), (text_b, neg_b) = operand(a), operand(b)
            if op == '+' and neg_b is not None:
                value = (f'{atom(text_a)} - {neg_b}', None)
            elif op == '+' and neg_a is not None:
                value = (f'{atom(text_b)} - {neg_a}', None)
            elif op == '-' and neg_b is not None:
                value = (f'{atom(text_a)} + {neg_b}', None)
            else:
                value = (f'{atom(text_a)} {op} {atom(text_b)}', None)
        if uses[name] == 1 and len(value[0]) < _MAX_INLINE_TEXT:
            pending[name] = value
        else:
            out.append(f'    {name} = {value[0]}')
    return out


def compile_kernel(sparse, inline=True):
    """
    Straight-line Python function of :func:`_recursion` for the constants ``sparse``.

    Signature ``kernel(c1..c6, s1..s6, qd1..qd6, qdd1..qdd6, g) -> 6 torques``, with ``c``, ``s``
    the cosines and sines of theta_i; works on floats and on (N,) arrays alike. The trace removes
    the Python loops and the zero products of the generic recursion (about 3x faster); single-use
    temporaries are then written into their use (:func:`_inline_single_use`, 1.6x faster on
    floats; ``inline=False``: one statement per operation). The generated text is the kernel's
    ``source`` attribute.
    """
    n_links = len(sparse[1])
    lines = []
    args = [f'{kind}{i + 1}' for kind in ('c', 's', 'qd', 'qdd') for i in range(n_links)]
    syms = [_Sym(a, lines) for a in args]
    k = n_links
    tau = _recursion(sparse, syms[:k], syms[k:2 * k], syms[2 * k:3 * k], syms[3 * k:],
                     _Sym('g', lines))
    returned = [_Sym.ref(t) for t in tau]
    body = _inline_single_use(lines, returned) if inline else lines
    source = '\n'.join([f'def kernel({", ".join(args)}, g):', *body,
                        f'    return ({", ".join(returned)},)', ''])
    namespace = {}
    exec(compile(source, '<hubo_dynamics.rnea_codegen kernel>', 'exec'), namespace)  # noqa: S102
    kernel = namespace['kernel']
    kernel.source = source
    return kernel
