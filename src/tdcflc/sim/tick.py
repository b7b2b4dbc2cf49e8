"""The compiled tick's tables: which controllers it runs, and where their arrays are.

:func:`compiled_plan` tells whether every group of a run can go through the one compiled call of
:func:`tdcflc.sim.tick_kernel.tick` (the fast path of :class:`~tdcflc.sim.loop.ClosedLoop`):
the controllers it knows are :class:`~tdcflc.control.TDC` with no correction or one of
:class:`~tdcflc.control.LinearCorrection`, :class:`~tdcflc.control.TerminalSlidingCorrection`,
:class:`~tdcflc.control.FuzzyCorrection` (with a FIS of :mod:`tdcflc.fuzzy`) or
:class:`~tdcflc.control.pwl.PwlCorrection`; the benchmark's
:class:`~tdcflc.control.variants.VariantTDC` with one of these, an
:class:`~tdcflc.control.variants.AsmcCorrection` or a
:class:`~tdcflc.control.variants.PntsmCorrection`; the :class:`~tdcflc.control.PD` and the
:class:`~tdcflc.sim.servo.PDServo` (exactly these classes: a
subclass may change ``torque``). Any other controller or correction (one registered from
outside, a :class:`~tdcflc.sim.hardware.HardwareInterface`, computed torque) runs the whole run
through the general path, which calls each controller's ``torque()`` from Python every tick (a
few microseconds more per tick; the same results).

:class:`TickTables` lays out the kernel's address, size and scalar tables for one run. The
kernel works on the controllers' own arrays (their state, their outputs, the ``s`` and
``last_correction`` views), so a controller's state after a compiled run is what its own
``torque()`` calls would have left, and both paths can follow each other within a run.
"""

from __future__ import annotations

import ctypes
import warnings

import mujoco
import numpy as np

from tdcflc.control.corrections import (
    FuzzyCorrection,
    LinearCorrection,
    TerminalSlidingCorrection,
)
from tdcflc.control.pd import PD
from tdcflc.control.pwl import PwlCorrection
from tdcflc.control.tdc import TDC
from tdcflc.control.variants import AsmcCorrection, PntsmCorrection, VariantTDC
from tdcflc.fuzzy.packing import with_scratch
from tdcflc.sim import tick_kernel as TK
from tdcflc.sim.kernels import FRICTION_DOF
from tdcflc.sim.servo import PDServo

_EFC_FIELDS = ("efc_type", "efc_id", "efc_force")
_MAX_WORDS = 1 << 20  # a bound on the scan of mjData (8 MB; the struct is far smaller)
_efc_words_cache: list[tuple[int, int, int]] = []
_warned: set[str] = set()


_STATELESS = {
    LinearCorrection: TK.CORR_LINEAR,
    TerminalSlidingCorrection: TK.CORR_TSM,
    FuzzyCorrection: TK.CORR_FUZZY,
    PwlCorrection: TK.CORR_PWL,
}
# the corrections with state or that read the joint errors: only under VariantTDC, which
# commits their state and hands them e (under a plain TDC they behave otherwise: the general path)
_VARIANT = {AsmcCorrection: TK.CORR_ASMC, PntsmCorrection: TK.CORR_PNTSM}


def _correction_kind(corr, variant: bool = False) -> int | None:
    if corr is None:
        return TK.CORR_NONE
    kind = _STATELESS.get(type(corr))
    if kind is None and variant:
        kind = _VARIANT.get(type(corr))
    if kind == TK.CORR_FUZZY and not hasattr(corr.fis, "_packed"):
        return None  # a FIS from elsewhere: its own evaluator, from Python
    return kind


def controller_kind(ctl) -> int | None:
    """The kernel's code of ``ctl`` (``KIND_*``), or None when only the general path runs it."""
    if type(ctl) is TDC or type(ctl) is VariantTDC:
        variant = type(ctl) is VariantTDC
        return TK.KIND_TDC if _correction_kind(ctl.correction, variant) is not None else None
    if type(ctl) is PD:
        return TK.KIND_PD
    if type(ctl) is PDServo:
        return TK.KIND_SERVO
    return None


def compiled_plan(controllers) -> bool:
    """True if the compiled tick runs every one of ``controllers``."""
    return all(controller_kind(c) is not None for c in controllers)


def _addr(a: np.ndarray) -> int:
    return int(a.__array_interface__["data"][0])


def _word(address: int) -> int:
    return ctypes.c_int64.from_address(address).value


def mjdata_pointer_layout() -> dict[str, int] | None:
    """Word offsets, relative to the ``qpos`` pointer, of ``efc_type``, ``efc_id`` and
    ``efc_force`` in ``mjData``, from the struct's field list that MuJoCo ships with its Python
    bindings (``mujoco.introspect``, generated from ``mjdata.h`` of the installed version): every
    field from ``qpos`` to ``efc_force`` must be a pointer (one 8-byte word each). None when the
    list is missing or laid out otherwise."""
    try:
        from mujoco.introspect import structs
    except ImportError:
        return None
    fields = getattr(structs.STRUCTS.get("mjData"), "fields", None) or ()
    names = [f.name for f in fields]
    try:
        i0, i_end = names.index("qpos"), names.index("efc_force")
    except ValueError:
        return None
    if not all(type(f.type).__name__ == "PointerType" for f in fields[i0 : i_end + 1]):
        return None
    return {name: names.index(name) - i0 for name in _EFC_FIELDS}


def _warn_fallback(why: str) -> None:
    if why not in _warned:
        _warned.add(why)
        warnings.warn(
            f"the compiled tick cannot read MuJoCo {mujoco.__version__}'s constraint arrays "
            f"({why}); runs with sticking friction take the general path (the same results, "
            "a few microseconds per tick slower)",
            RuntimeWarning,
            stacklevel=3,
        )


def efc_pointer_words(data) -> tuple[int, int, int] | None:
    """Word offsets, in ``mjData`` itself, of its pointers ``efc_type``, ``efc_id`` and
    ``efc_force`` (MuJoCo re-allocates these arrays in every step: the kernel reads the pointers
    there); None, with a warning, when they cannot be found.

    The offsets come from MuJoCo's own description of the struct
    (:func:`mjdata_pointer_layout`), anchored at the word that holds the ``qpos`` pointer (found
    by its value, which no other pointer has), and each is checked against the current address
    of its array before it is used (at every set-up). Without that description (an older
    binding), the words are found by the arrays' addresses after the ``qpos`` pointer and must
    be consecutive as in ``mjdata.h`` (``efc_type``, ``efc_id``; ``efc_force`` later)."""
    if data.nefc == 0:
        return None
    base = int(data._address)
    targets = [_addr(getattr(data, f)) for f in _EFC_FIELDS]
    for words in _efc_words_cache:
        if [_word(base + 8 * w) for w in words] == targets:
            return words
    qpos = _addr(data.qpos)
    # the words holding the qpos address: the buffer's start may be qpos too, so every one
    # (up to a few) is tried as the anchor
    first = next((w for w in range(_MAX_WORDS) if _word(base + 8 * w) == qpos), None)
    anchors = [] if first is None else [w for w in range(first, first + 8)
                                        if _word(base + 8 * w) == qpos]  # fmt: skip
    if not anchors:
        _warn_fallback("no qpos pointer in mjData")
        return None
    layout = mjdata_pointer_layout()
    if layout is not None:
        words = next(
            (
                ws
                for ws in (tuple(a + layout[f] for f in _EFC_FIELDS) for a in anchors)
                if [_word(base + 8 * w) for w in ws] == targets
            ),
            tuple(anchors[-1] + layout[f] for f in _EFC_FIELDS),
        )
    else:
        found: dict[int, int] = {}
        for w in range(anchors[-1] + 1, anchors[-1] + 1 + 4096):
            v = _word(base + 8 * w)
            for i, t in enumerate(targets):
                if v == t and i not in found:
                    found[i] = w
            if len(found) == 3:
                break
        words = tuple(found.get(i, -1) for i in range(3))
        if not (words[0] >= 0 and words[1] == words[0] + 1 and words[1] < words[2]):
            _warn_fallback("mujoco.introspect is missing and the pointer scan found no layout")
            return None
    if [_word(base + 8 * w) for w in words] != targets:
        _warn_fallback(f"the pointers are not at the words {words} that mujoco.introspect gives")
        return None
    _efc_words_cache.append(words)
    return words


def friction_rows(data, dofs: np.ndarray) -> np.ndarray | None:
    """The constraint row of each dof's dry friction in the current ``efc`` arrays (the search
    of :func:`tdcflc.sim.kernels.friction_into`), or None when a dof has none."""
    et, eid = data.efc_type, data.efc_id
    rows = []
    for dof in dofs:
        hit = [
            r for r in range(data.ne, data.ne + data.nf) if et[r] == FRICTION_DOF and eid[r] == dof
        ]
        if not hit:
            return None
        rows.append(hit[0])
    return np.array(rows, dtype=np.int64)


class TickTables:
    """The address (``A``), size (``D``) and scalar (``F``) tables of one run's compiled tick.

    ``loop`` is the :class:`~tdcflc.sim.loop.ClosedLoop` (its buffers), ``groups`` its
    ``(controller, slice, feed-forward array or None, reset_on_support_change)``; every array
    whose address is in the tables is kept here, so none is freed while the tables live.
    ``ok`` is False when the run cannot use the compiled tick (its friction rows were not
    found); the loop then runs the general path.
    """

    def __init__(self, loop, groups) -> None:
        data, model = loop.data, loop.model
        n = len(loop.joint_names)
        T = loop.n_ticks
        keep: list = [data]
        self.ok = True
        ff = np.zeros((T, n))
        ng = len(groups)
        A = np.zeros(TK.A_G0 + TK.GA * ng, dtype=np.int64)
        D = np.zeros(TK.D_G0 + TK.GD * ng, dtype=np.int64)
        F = np.zeros(TK.F_G0 + TK.GF * ng)

        def put(slot: int, arr: np.ndarray) -> None:
            keep.append(arr)
            A[slot] = _addr(arr)

        for slot, arr in (
            (TK.A_QPOS, data.qpos), (TK.A_QVEL, data.qvel), (TK.A_AFRC, data.actuator_force),
            (TK.A_SDATA, data.sensordata), (TK.A_CTRL, data.ctrl),
            (TK.A_QFRC, data.qfrc_applied), (TK.A_XPOS, data.xpos), (TK.A_XMAT, data.xmat),
            (TK.A_ST, loop._st), (TK.A_IDX, loop._idx), (TK.A_PAR, loop._par),
            (TK.A_QR, loop._qr), (TK.A_QDR, loop._qdr), (TK.A_QDDR, loop._qddr),
            (TK.A_NOISE, loop._noise), (TK.A_L, loop._L), (TK.A_LQPOS, loop._log_qpos),
            (TK.A_C, loop._C), (TK.A_LAY, loop._lay), (TK.A_CRIT, loop._crit),
            (TK.A_FAULT, loop._fault), (TK.A_CHANGE, loop._change), (TK.A_LS, loop._log_s),
            (TK.A_LC, loop._log_corr), (TK.A_FF, ff),
            (TK.A_GXPOS, data.geom_xpos), (TK.A_GXMAT, data.geom_xmat), (TK.A_FEET, loop._feet),
            (TK.A_FBOX, loop._feet_box), (TK.A_H, loop._H), (TK.A_M, loop._M),
        ):  # fmt: skip
            if not (arr.flags.c_contiguous and arr.flags.aligned):
                raise AssertionError(f"tick table: a buffer is not C-contiguous: {arr.shape}")
            put(slot, arr)
        # the logs' rows: the whole run's, or the summary log's window (then the inputs' rows
        # are addressed from the window's first tick, :meth:`shift`)
        D[TK.D_N], D[TK.D_T], D[TK.D_NQ], D[TK.D_NV] = n, loop._L.shape[1], model.nq, model.nv
        D[TK.D_NU], D[TK.D_NSD], D[TK.D_NBODY] = model.nu, data.sensordata.size, model.nbody
        D[TK.D_NLAY] = loop._lay.shape[0]
        D[TK.D_NGEOM] = model.ngeom
        D[TK.D_FEET] = int(loop._feet.max() >= 0)
        D[TK.D_EVERY] = int(loop.options.contact_log_every)
        F[TK.F_THR] = float(loop.options.contact_threshold_n)

        fdof = loop._fdof
        if fdof.size:
            words = efc_pointer_words(data)
            rows = friction_rows(data, fdof)
            if words is None or rows is None:
                self.ok = False
            else:
                D[TK.D_NFR] = fdof.size
                D[TK.D_W_ET], D[TK.D_W_ID], D[TK.D_W_EF] = words
                D[TK.D_NWORDS] = words[2] + 1
                D[TK.D_NROWS] = int(rows.max()) + 1
                A[TK.A_STRUCT] = int(data._address)
                put(TK.A_FDOF, np.ascontiguousarray(fdof, dtype=np.int64))
                put(TK.A_FCOL, np.ascontiguousarray(loop._fcol, dtype=np.int64))
                put(TK.A_FROW, rows)

        D[TK.D_NG] = ng
        for g, (ctl, sl, ffg, reset) in enumerate(groups):
            ab, db, fb = TK.A_G0 + g * TK.GA, TK.D_G0 + g * TK.GD, TK.F_G0 + g * TK.GF
            kind = controller_kind(ctl)
            D[db + TK.GD_KIND], D[db + TK.GD_START], D[db + TK.GD_STOP] = kind, sl.start, sl.stop
            D[db + TK.GD_RESET] = int(bool(reset))
            if ffg is not None:
                D[db + TK.GD_FF] = 1
                ff[:, sl] = ffg
            put(ab + TK.GA_SARR, ctl.s)
            put(ab + TK.GA_CARR, ctl.last_correction)
            if kind == TK.KIND_TDC:
                self._tdc(ctl, A, D, F, ab, db, fb, put)
            elif kind == TK.KIND_PD:
                put(ab + TK.GA_PAR, ctl._par)
                put(ab + TK.GA_S, ctl._buf)
                put(ab + TK.GA_OUT, ctl._out)
            else:
                gains = ctl.gains
                F[fb + TK.GF_KP] = gains.kp_nm_rad
                F[fb + TK.GF_KD] = gains.kd_nm_s_rad
                F[fb + TK.GF_JFF] = gains.inertia_ff_kg_m2
                F[fb + TK.GF_LIM] = -1.0 if ctl._limit is None else ctl._limit
                put(ab + TK.GA_OUT, ctl._tau)
        for arr in keep[1:]:
            if isinstance(arr, np.ndarray) and not (arr.flags.c_contiguous and arr.flags.aligned):
                raise AssertionError("tick table: a controller array is not C-contiguous")
        self.A, self.D, self.F, self._keep = A, D, F, keep
        self._inputs = {
            slot: (int(A[slot]), arr.strides[0])
            for slot, arr in (
                (TK.A_QR, loop._qr), (TK.A_QDR, loop._qdr), (TK.A_QDDR, loop._qddr),
                (TK.A_NOISE, loop._noise), (TK.A_CHANGE, loop._change), (TK.A_FF, ff),
            )
        }  # fmt: skip

    def shift(self, base: int) -> None:
        """Address the inputs (reference, noise, contact changes, feed-forward) from tick
        ``base`` on: the kernel's tick index is then the row in the summary log's window."""
        for slot, (addr, stride) in self._inputs.items():
            self.A[slot] = addr + base * stride

    @staticmethod
    def _tdc(ctl: TDC, A, D, F, ab, db, fb, put) -> None:
        put(ab + TK.GA_PAR, ctl._par)
        put(ab + TK.GA_CFG, ctl._cfg)
        put(ab + TK.GA_S, ctl._S)
        put(ab + TK.GA_OUT, ctl._out)
        corr = ctl.correction
        kind = _correction_kind(corr, type(ctl) is VariantTDC)
        D[db + TK.GD_CORR] = kind
        if kind == TK.CORR_LINEAR:
            put(ab + TK.GA_C1, np.ascontiguousarray(corr.gain, dtype=np.float64))
        elif kind == TK.CORR_TSM:
            put(ab + TK.GA_C1, np.ascontiguousarray(corr.gain, dtype=np.float64))
            put(ab + TK.GA_C2, np.ascontiguousarray(corr.power, dtype=np.float64))
        elif kind == TK.CORR_FUZZY:
            fd, ia, work = corr.fis._packed()
            buf = with_scratch(fd, work)  # this run's own constants + scratch
            ia = np.ascontiguousarray(ia, dtype=np.int64)
            put(ab + TK.GA_C1, np.ascontiguousarray(corr._inv_se, dtype=np.float64))
            put(ab + TK.GA_C2, np.ascontiguousarray(corr._inv_sde, dtype=np.float64))
            put(ab + TK.GA_C3, np.ascontiguousarray(corr._k_over_w, dtype=np.float64))
            put(ab + TK.GA_X, corr._x)
            put(ab + TK.GA_Y, corr._y)
            put(ab + TK.GA_FD, buf)
            put(ab + TK.GA_IA, ia)
            D[db + TK.GD_NFD], D[db + TK.GD_NIA] = buf.size, ia.size
            F[fb + TK.GF_Y0] = corr.y0
        elif kind == TK.CORR_PWL:
            put(ab + TK.GA_C1, np.ascontiguousarray(corr._inv_se, dtype=np.float64))
            put(ab + TK.GA_C2, np.ascontiguousarray(corr._inv_sde, dtype=np.float64))
            put(ab + TK.GA_C3, np.ascontiguousarray(corr._k_over_w, dtype=np.float64))
            put(ab + TK.GA_X, np.ascontiguousarray(corr.knots, dtype=np.float64))
            put(ab + TK.GA_Y, np.ascontiguousarray(corr.V, dtype=np.float64))
            F[fb + TK.GF_P1] = float(corr.shape.w_derr)
        elif kind == TK.CORR_ASMC:  # the correction's own state arrays (K_k, K_{k+1})
            put(ab + TK.GA_C1, corr.gain)
            put(ab + TK.GA_C2, np.ascontiguousarray(corr.kmin, dtype=np.float64))
            put(ab + TK.GA_C3, np.ascontiguousarray(corr.eps, dtype=np.float64))
            put(ab + TK.GA_X, np.ascontiguousarray(corr.alpha, dtype=np.float64))
            put(ab + TK.GA_FD, corr._next)
            F[fb + TK.GF_P1] = float(corr.dt)
        elif kind == TK.CORR_PNTSM:  # e is written into the correction's own buffer
            put(ab + TK.GA_C1, corr.errors)
            put(ab + TK.GA_C2, np.ascontiguousarray(corr.gamma, dtype=np.float64))
            put(ab + TK.GA_C3, np.ascontiguousarray(corr.k1, dtype=np.float64))
            put(ab + TK.GA_X, np.ascontiguousarray(corr.k2, dtype=np.float64))
            F[fb + TK.GF_P1], F[fb + TK.GF_P2] = float(corr.power), float(corr.rho)
