"""The Mamdani fuzzy inference system: build once, evaluate in batches through a compiled kernel.

Inference (paper §2.2; MATLAB's ``mamfis`` semantics):

1. fuzzify each input (clipped to its range when ``clip_inputs``),
2. firing strength of a rule = AND (min | prod) or OR (max | probor) of its clauses
   (``not`` = 1 - mu), times its weight,
3. implication (min | prod) of each consequent set by the firing strength,
4. aggregation (max | sum | probor) over the rules,
5. defuzzification: centroid, bisector, mom, som, lom.

``sampling="exact"`` (default) integrates the piecewise-linear aggregated set exactly between its
breakpoints; ``sampling="matlab"`` reproduces MATLAB's ``evalfis``: the output range sampled at
``num_sample_points`` points (101) and, for the centroid, ``sum(y * mu) / sum(mu)``.
When no rule fires (or the aggregated set has zero area) the output is the output variable's
``default`` (the middle of its range unless set), never NaN.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numba.core.errors
import numpy as np

from tdcflc.errors import ParameterError, check_choice
from tdcflc.fuzzy import kernel as K
from tdcflc.fuzzy.membership import KIND_CODES
from tdcflc.fuzzy.rules import Rule, parse_rule
from tdcflc.fuzzy.variables import InputVariable, OutputVariable

AndMethod = Literal["min", "prod"]
OrMethod = Literal["max", "probor"]
ImpMethod = Literal["min", "prod"]
AggMethod = Literal["max", "sum", "probor"]
DefuzzMethod = Literal["centroid", "bisector", "mom", "som", "lom"]
Sampling = Literal["exact", "matlab"]

AND_METHODS = ("min", "prod")
OR_METHODS = ("max", "probor")
IMP_METHODS = ("min", "prod")
AGG_METHODS = ("max", "sum", "probor")
DEFUZZ_METHODS = ("centroid", "bisector", "mom", "som", "lom")
SAMPLINGS = ("exact", "matlab")

#: ``ev(x, out)``: x (n, n_inputs) C-contiguous float64 -> out (n,) or (n, n_outputs), in place.
Evaluator = Callable[[np.ndarray, np.ndarray], None]


@dataclass(frozen=True, kw_only=True)
class MamdaniFIS:
    """A Mamdani fuzzy inference system.

    Args:
        name: System name (written to ``.fis`` files).
        inputs, outputs: The linguistic variables, in order.
        rules: :class:`Rule` objects or rule texts
            (``"if err is NB and derr is N then u is HIGH"``), parsed once here.
        and_method, or_method, implication, aggregation, defuzzification: the operators.
        sampling: ``"exact"`` (closed-form integration) or ``"matlab"`` (MATLAB's sampled
            defuzzification with ``num_sample_points`` samples of each output range).
        clip_inputs: Clip inputs to their ranges (default True). If False, the membership
            functions are evaluated where the input is (shoulders then keep their end values).
        output_tolerance: Membership error allowed when a smooth output set (gaussmf, gbellmf,
            sigmf) is replaced by its piecewise-linear interpolant in exact mode.
    """

    name: str = "fis"
    inputs: tuple[InputVariable, ...]
    outputs: tuple[OutputVariable, ...]
    rules: tuple[Rule, ...]
    and_method: AndMethod = "min"
    or_method: OrMethod = "max"
    implication: ImpMethod = "min"
    aggregation: AggMethod = "max"
    defuzzification: DefuzzMethod = "centroid"
    sampling: Sampling = "exact"
    num_sample_points: int = 101
    clip_inputs: bool = True
    output_tolerance: float = 1e-6
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        inputs = tuple(self.inputs)
        outputs = tuple(self.outputs)
        if not inputs or not all(isinstance(v, InputVariable) for v in inputs):
            raise ParameterError(
                f"inputs must be a non-empty sequence of InputVariable, got {inputs}"
            )
        if not outputs or not all(isinstance(v, OutputVariable) for v in outputs):
            raise ParameterError(
                f"outputs must be a non-empty sequence of OutputVariable, got {outputs}"
            )
        names = [v.name for v in (*inputs, *outputs)]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ParameterError(f"variable names must be unique, repeated: {', '.join(dup)}")
        check_choice("and_method", self.and_method, AND_METHODS)
        check_choice("or_method", self.or_method, OR_METHODS)
        check_choice("implication", self.implication, IMP_METHODS)
        check_choice("aggregation", self.aggregation, AGG_METHODS)
        check_choice("defuzzification", self.defuzzification, DEFUZZ_METHODS)
        check_choice("sampling", self.sampling, SAMPLINGS)
        if int(self.num_sample_points) != self.num_sample_points or self.num_sample_points < 2:
            raise ParameterError(
                f"num_sample_points must be an integer >= 2, got {self.num_sample_points!r}"
            )
        if not (0.0 < float(self.output_tolerance) < 1.0):
            raise ParameterError(
                f"output_tolerance must be in (0, 1), got {self.output_tolerance!r}"
            )
        rules = []
        for r in self.rules:
            rule = parse_rule(r, inputs, outputs) if isinstance(r, str) else r
            if not isinstance(rule, Rule):
                raise ParameterError(f"rules must be Rule objects or rule texts, got {r!r}")
            rule.check(inputs, outputs)
            rules.append(rule)
        if not rules:
            raise ParameterError("a FIS needs at least one rule")
        object.__setattr__(self, "inputs", inputs)
        object.__setattr__(self, "outputs", outputs)
        object.__setattr__(self, "rules", tuple(rules))
        object.__setattr__(self, "num_sample_points", int(self.num_sample_points))

    # ---------------------------------------------------------------- description
    @property
    def n_inputs(self) -> int:
        return len(self.inputs)

    @property
    def n_outputs(self) -> int:
        return len(self.outputs)

    def rule_texts(self) -> list[str]:
        """The rules in the text DSL."""
        return [r.to_text(self.inputs, self.outputs) for r in self.rules]

    # ---------------------------------------------------------------- evaluation
    def evaluate(self, x) -> np.ndarray | float:
        """Evaluate the FIS.

        Args:
            x: shape (n, n_inputs) for n points, or (n_inputs,) for one point.

        Returns:
            shape (n,) for one output, (n, n_outputs) for several; a float (or (n_outputs,)) for a
            single point. Inputs outside the ranges are clipped (``clip_inputs``).

        Raises:
            ParameterError: wrong shape or a non-finite input (before any work).
        """
        arr = np.ascontiguousarray(x, dtype=np.float64)
        single = arr.ndim == 1
        if single:
            arr = arr.reshape(1, -1)
        if arr.ndim != 2 or arr.shape[1] != self.n_inputs:
            raise ParameterError(
                f"x must have shape (n, {self.n_inputs}) or ({self.n_inputs},) for inputs "
                f"{[v.name for v in self.inputs]}, got shape {np.shape(x)}"
            )
        bad = ~np.isfinite(arr)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise ParameterError(
                f"input {self.inputs[j].name!r} of point {i} is {float(arr[i, j])!r}; "
                "inputs must be finite"
            )
        fd, ia, work_size = self._packed()
        out = np.empty(arr.shape[0] * self.n_outputs)  # the kernel writes a flat array
        K.evaluate_into(arr, out, _with_scratch(fd, work_size), ia)
        if self.n_outputs > 1:
            out = out.reshape(arr.shape[0], self.n_outputs)
        if single:
            return float(out[0]) if self.n_outputs == 1 else out[0]
        return out

    def __call__(self, x) -> np.ndarray | float:
        return self.evaluate(x)

    def evaluator(self) -> Evaluator:
        """The fast path: ``ev = fis.evaluator(); ev(x, out)``.

        ``x`` is a C-contiguous float64 array of shape (n, n_inputs); ``out`` a preallocated
        float64 array of shape (n,) (one output) or (n, n_outputs). Nothing is allocated per call.
        The kernel is compiled by numba on the first call ever (a few seconds) and cached on disk
        (``cache=True``), so later processes load it in well under a second. An evaluator owns its
        scratch buffer: use one evaluator per thread.

        Raises (from ``ev``):
            ParameterError: mismatched shapes, or a non-finite input (checked for every row
            before any is evaluated; ``out`` is then untouched).
        """
        fd, ia, work_size = self._packed()
        buf = _with_scratch(fd, work_size)  # this evaluator's own constants + scratch
        kern = K.evaluate_into
        names = [v.name for v in self.inputs]
        n_in, n_out = self.n_inputs, self.n_outputs

        def ev(x: np.ndarray, out: np.ndarray) -> None:
            try:
                if n_out > 1:  # one compiled signature: a flat C-contiguous out
                    if not out.flags.c_contiguous:
                        raise ValueError
                    out = out.reshape(-1)
                status = kern(x, out, buf, ia)
            except (
                AttributeError,
                TypeError,
                ValueError,
                NotImplementedError,
                numba.core.errors.TypingError,
            ):
                raise ParameterError(
                    f"evaluator: x must be a C-contiguous float64 array of shape (n, {n_in}) and "
                    f"out a C-contiguous float64 array of n*{n_out} elements; got x "
                    f"{getattr(x, 'dtype', type(x).__name__)} {np.shape(x)}, out "
                    f"{getattr(out, 'dtype', type(out).__name__)} {np.shape(out)}"
                ) from None
            if status:
                if status < 0:
                    raise ParameterError(
                        f"evaluator: x must have shape (n, {n_in}) and out n*{n_out} elements; "
                        f"got x {x.shape}, out {out.shape}"
                    )
                raise ParameterError(
                    f"evaluator: row {status - 1} of x holds a non-finite input "
                    f"{x[status - 1].tolist()} for {names}"
                )

        return ev

    # ---------------------------------------------------------------- packing
    def _packed(self) -> tuple[np.ndarray, np.ndarray, int]:
        K.ensure_compiled()
        if "packed" not in self._cache:
            self._cache["packed"] = _pack(self)
        return self._cache["packed"]


def _with_scratch(fd: np.ndarray, work_size: int) -> np.ndarray:
    """A writable copy of the packed constants followed by ``work_size`` zeros of scratch."""
    return np.concatenate([fd, np.zeros(work_size)])


def _piece_values(vx: np.ndarray, vy: np.ndarray, u0: float, u1: float) -> tuple[float, float]:
    """Values at u0 and u1 of the linear piece of (vx, vy) that covers (u0, u1)."""
    mid = 0.5 * (u0 + u1)
    j = int(np.searchsorted(vx, mid, side="right")) - 1
    if j < 0:
        return float(vy[0]), float(vy[0])
    if j >= len(vx) - 1:
        return float(vy[-1]), float(vy[-1])
    x0, x1, y0, y1 = vx[j], vx[j + 1], vy[j], vy[j + 1]
    slope = (y1 - y0) / (x1 - x0)
    return float(y0 + slope * (u0 - x0)), float(y0 + slope * (u1 - x0))


def _pack(fis: MamdaniFIS) -> tuple[np.ndarray, np.ndarray, int]:
    """Pack the FIS into (fd float64, ia int64, work size) for :func:`kernel.evaluate_into`."""
    fparts: list[np.ndarray] = []
    iparts: list[np.ndarray] = []
    header = np.zeros(K.HEADER_SIZE, dtype=np.int64)
    f_len = [0]
    i_len = [K.HEADER_SIZE]

    def fput(slot: int, arr) -> None:
        a = np.asarray(arr, dtype=np.float64).ravel()
        header[slot] = f_len[0]
        fparts.append(a)
        f_len[0] += a.size

    def iput(slot: int, arr) -> None:
        a = np.asarray(arr, dtype=np.int64).ravel()
        header[slot] = i_len[0]
        iparts.append(a)
        i_len[0] += a.size

    n_in, n_out, n_rules = fis.n_inputs, fis.n_outputs, len(fis.rules)
    header[K.H_N_IN], header[K.H_N_OUT], header[K.H_N_RULES] = n_in, n_out, n_rules
    header[K.H_AND] = AND_METHODS.index(fis.and_method)
    header[K.H_OR] = OR_METHODS.index(fis.or_method)
    header[K.H_IMP] = IMP_METHODS.index(fis.implication)
    header[K.H_AGG] = AGG_METHODS.index(fis.aggregation)
    header[K.H_DEFUZZ] = DEFUZZ_METHODS.index(fis.defuzzification)
    header[K.H_SAMPLED] = int(fis.sampling == "matlab")
    ns = fis.num_sample_points
    header[K.H_N_SAMPLES] = ns
    header[K.H_CLIP] = int(fis.clip_inputs)

    # inputs and their membership functions
    mf_start, kinds, pars = [0], [], []
    for var in fis.inputs:
        for _, mf in var.sets:
            kinds.append(KIND_CODES[mf.kind])
            pars.append([*mf.params, *([0.0] * (4 - len(mf.params)))])
        mf_start.append(len(kinds))
    header[K.H_N_MF] = len(kinds)
    iput(K.H_MF_START, mf_start)
    iput(K.H_MF_KIND, kinds)
    fput(K.H_F_MF_PAR, pars)
    fput(K.H_F_IN_RANGE, [v.range for v in fis.inputs])

    # rules
    # each clause -> a slot of the kernel's degree array: 2m "is", 2m+1 "is not",
    # 2 n_mf the constant 1 (unused input, and-rule), 2 n_mf + 1 the constant 0 (or-rule)
    n_mf = len(kinds)
    slots, ops = [], []
    for r in fis.rules:
        for j, a in enumerate(r.antecedent):
            if a > 0:
                slots.append(2 * (mf_start[j] + a - 1))
            elif a < 0:
                slots.append(2 * (mf_start[j] - a - 1) + 1)
            else:
                slots.append(2 * n_mf + (0 if r.connective == "and" else 1))
        if r.connective == "and":
            ops.append(0 if fis.and_method == "min" else 1)
        else:
            ops.append(2 if fis.or_method == "max" else 3)
    iput(K.H_ANT, slots)
    iput(K.H_CONN, ops)
    # sparse firing: an and-rule with a plain (not negated) clause on MF m fires only if mu_m > 0;
    # list it under that MF (its "pivot"); every other rule is evaluated always ("dense")
    pivots: list[list[int]] = [[] for _ in range(n_mf)]
    dense = []
    for k, r in enumerate(fis.rules):
        plain = [j for j, a in enumerate(r.antecedent) if a > 0]
        if r.connective == "and" and plain:
            j = plain[0]
            pivots[mf_start[j] + r.antecedent[j] - 1].append(k)
        else:
            dense.append(k)
    iput(K.H_PIV_START, np.cumsum([0] + [len(p) for p in pivots]))
    iput(K.H_PIV_RULES, [k for p in pivots for k in p] or [0])
    iput(K.H_DENSE, dense or [0])
    header[K.H_N_DENSE] = len(dense)
    header[K.H_HAS_NOT] = int(any(a < 0 for r in fis.rules for a in r.antecedent))
    iput(K.H_CONS, [r.consequent for r in fis.rules])
    fput(K.H_F_WEIGHT, [r.weight for r in fis.rules])

    # outputs: knots, per-segment end values of every set, and MATLAB samples
    n_sets = [len(v.sets) for v in fis.outputs]
    iput(K.H_OUT_NSETS, n_sets)
    fput(K.H_F_OUT_RANGE, [v.range for v in fis.outputs])
    fput(K.H_F_DEFAULT, [v.default_value for v in fis.outputs])
    knots_all, segvals, samples = [], [], []
    knot_start, segval_start, samp_start = [0], [], []
    segact_sets: list[int] = []
    segact_ptrs: list[list[int]] = []
    n_seg_max = 0
    for var in fis.outputs:
        lo, hi = var.range
        verts = [mf.vertices(lo, hi, tolerance=fis.output_tolerance) for _, mf in var.sets]
        xs = np.concatenate([[lo, hi], *[vx for vx, _ in verts]])
        knots = np.unique(xs[(xs >= lo) & (xs <= hi)])
        knots_all.append(knots)
        knot_start.append(knot_start[-1] + knots.size)
        vals = np.zeros((knots.size - 1, len(var.sets), 2))
        for s in range(knots.size - 1):
            for k, (vx, vy) in enumerate(verts):
                vals[s, k] = _piece_values(vx, vy, knots[s], knots[s + 1])
        vals = np.clip(vals, 0.0, 1.0)
        seg_ptr = [len(segact_sets)]
        for sv in vals:
            segact_sets.extend(int(k) for k in np.flatnonzero((sv[:, 0] > 0) | (sv[:, 1] > 0)))
            seg_ptr.append(len(segact_sets))
        segact_ptrs.append(seg_ptr)
        segval_start.append(sum(v.size for v in segvals))
        segvals.append(vals.ravel())
        n_seg_max = max(n_seg_max, knots.size - 1)
        y = np.linspace(lo, hi, ns)
        mu = np.stack([mf(y) for _, mf in var.sets], axis=1)  # (ns, n_sets)
        samp_start.append(sum(v.size for v in samples))
        samples.append(np.concatenate([y, mu.ravel()]))
    iput(K.H_SEGACT, segact_sets)
    # per output, its (n_seg + 1) offsets into the sets list, then a pointer to each of them
    ptr_pos = []
    for seg_ptr in segact_ptrs:
        ptr_pos.append(i_len[0])
        iparts.append(np.asarray(seg_ptr, dtype=np.int64))
        i_len[0] += len(seg_ptr)
    iput(K.H_SEGACT_START, ptr_pos)
    iput(K.H_KNOT_START, knot_start)
    iput(K.H_SEGVAL_START, segval_start)
    iput(K.H_SAMP_START, samp_start)
    fput(K.H_F_KNOTS, np.concatenate(knots_all))
    fput(K.H_F_SEGVAL, np.concatenate(segvals))
    fput(K.H_F_SAMP, np.concatenate(samples))

    # Gauss-Legendre nodes on [0, 1], exact for the probor polynomial (degree <= rules + 1)
    n_gl = min(64, (n_rules + 3) // 2 + 1)
    gx, gw = np.polynomial.legendre.leggauss(n_gl)
    header[K.H_N_GL] = n_gl
    fput(K.H_F_GL_X, 0.5 * (gx + 1.0))
    fput(K.H_F_GL_W, 0.5 * gw)

    # scratch sizes
    n_sets_max = max(n_sets)
    kc = n_sets_max if fis.aggregation == "max" else n_rules
    max_cand = 2 + kc
    if fis.aggregation == "max":
        max_cand += (3 if fis.implication == "min" else 1) * kc * (kc - 1) // 2
    k_max = max(n_rules, n_sets_max)
    if fis.defuzzification == "centroid":
        max_pieces = 0
    else:
        sub = K.PROBOR_SUBDIV if fis.aggregation == "probor" else 1
        max_pieces = n_seg_max * (max_cand - 1) * sub + n_seg_max
    header[K.H_K_MAX] = k_max
    header[K.H_MAX_CAND] = max_cand
    header[K.H_MAX_PIECES] = max_pieces
    work_size = 2 * header[K.H_N_MF] + 2 + 2 * n_rules + 3 * k_max + max_cand + 4 * max_pieces + ns

    fd = np.ascontiguousarray(np.concatenate(fparts))
    header[K.H_W_BASE] = fd.size  # the evaluator appends the scratch region to its copy of fd
    ia = np.ascontiguousarray(np.concatenate([header, *iparts]))
    fd.setflags(write=False)
    ia.setflags(write=False)
    return fd, ia, int(work_size)
