"""``datagen.physics.fdlibm`` gives java.lang.StrictMath's bits, and the same bits on every CPU.

Reference set
-------------
``tests/physics/data/fdlibm_reference.npz`` holds, for each function, the raw IEEE bits
(uint64) of ``java.lang.StrictMath`` at the inputs :func:`reference_inputs` makes, plus a
SHA-256 of those inputs (so a change of the generator is reported as such, not as wrong bits).
The inputs are not stored: they come from a splitmix64 stream written out here in integer
numpy arithmetic (no numpy RNG, whose streams may change between versions), over ranges chosen
per function (random bit patterns over every exponent, subnormals, log-uniform magnitudes of
both signs, the reduction boundaries of each algorithm, multiples of pi/2 and their
neighbours, |x| up to 1e308 for sin/cos/tan, pairs of special values for the binary
functions), followed by a table of special values (+-0, +-inf, NaN, +-min subnormal, +-max,
+-1, ...).

It was made on 2026-12-22 with OpenJDK 17.0.15 (Debian), whose StrictMath is fdlibm 5.3 (the C
code compiled into libjava for sin, cos, tan, asin, acos, atan, atan2, log, log10, log1p,
expm1, sinh, cosh, tanh; the pure-Java ports FdLibm.Exp, Pow, Hypot and Cbrt, which give the
C code's results; sqrt is the IEEE operation), by

    javac -d /tmp/ref StrictRef.java          # the program JAVA_SOURCE below
    python tests/physics/test_fdlibm.py --regenerate /tmp/ref

which writes each input vector as little-endian float64 (pairs interleaved for atan2, pow,
hypot), runs ``java -cp /tmp/ref StrictRef FUNC IN OUT`` and stores OUT's bits.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")  # numpy reports fdlibm's
# IEEE flags (overflow of exp(1000), invalid of sin(inf), ...) as warnings, as for np.exp

DATA = Path(__file__).resolve().parent / "data" / "fdlibm_reference.npz"

UNARY = [
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "exp",
    "expm1",
    "log",
    "log10",
    "log1p",
    "sinh",
    "cosh",
    "tanh",
    "cbrt",
    "sqrt",
]
BINARY = ["atan2", "pow", "hypot"]
PER_FUNCTION = 17_000
"""Random inputs per function (before the special values)."""

JAVA_SOURCE = r"""
import java.nio.*;
import java.nio.file.*;

/** java StrictRef FUNC IN OUT: IN holds little-endian float64 arguments (pairs for atan2, pow,
 *  hypot), OUT gets the raw IEEE bits of java.lang.StrictMath.FUNC of each, little-endian. */
public class StrictRef {
    public static void main(String[] a) throws Exception {
        String f = a[0];
        ByteBuffer in = ByteBuffer.wrap(Files.readAllBytes(Paths.get(a[1]))).order(ByteOrder.LITTLE_ENDIAN);
        boolean two = f.equals("atan2") || f.equals("pow") || f.equals("hypot");
        int n = in.remaining() / 8 / (two ? 2 : 1);
        ByteBuffer out = ByteBuffer.allocate(8 * n).order(ByteOrder.LITTLE_ENDIAN);
        for (int i = 0; i < n; i++) {
            double x = in.getDouble(), r;
            if (two) {
                double y = in.getDouble();
                switch (f) {
                    case "atan2": r = StrictMath.atan2(x, y); break;
                    case "pow": r = StrictMath.pow(x, y); break;
                    default: r = StrictMath.hypot(x, y);
                }
            } else {
                switch (f) {
                    case "sin": r = StrictMath.sin(x); break;
                    case "cos": r = StrictMath.cos(x); break;
                    case "tan": r = StrictMath.tan(x); break;
                    case "asin": r = StrictMath.asin(x); break;
                    case "acos": r = StrictMath.acos(x); break;
                    case "atan": r = StrictMath.atan(x); break;
                    case "exp": r = StrictMath.exp(x); break;
                    case "expm1": r = StrictMath.expm1(x); break;
                    case "log": r = StrictMath.log(x); break;
                    case "log10": r = StrictMath.log10(x); break;
                    case "log1p": r = StrictMath.log1p(x); break;
                    case "sinh": r = StrictMath.sinh(x); break;
                    case "cosh": r = StrictMath.cosh(x); break;
                    case "tanh": r = StrictMath.tanh(x); break;
                    case "cbrt": r = StrictMath.cbrt(x); break;
                    case "sqrt": r = StrictMath.sqrt(x); break;
                    default: throw new IllegalArgumentException(f);
                }
            }
            out.putLong(Double.doubleToRawLongBits(r));
        }
        Files.write(Paths.get(a[2]), out.array());
    }
}
"""

# --------------------------------------------------------------------------------------------
# deterministic inputs

_M64 = np.uint64(0xFFFFFFFFFFFFFFFF)


def _splitmix64(seed: int, n: int) -> np.ndarray:
    """n uint64 from splitmix64 started at ``seed`` (Steele, Lea, Flood 2014)."""
    with np.errstate(over="ignore"):
        z = np.uint64(seed) + np.arange(1, n + 1, dtype=np.uint64) * np.uint64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        return z ^ (z >> np.uint64(31))


class _Stream:
    """Deterministic doubles of several kinds from one seed."""

    def __init__(self, seed: int):
        self.seed = seed * 1_000_003
        self.calls = 0

    def _u64(self, n: int) -> np.ndarray:
        self.calls += 1
        return _splitmix64(self.seed + self.calls * 0x1234567, n)

    def unit(self, n: int) -> np.ndarray:
        """Uniform in [0, 1), exact multiples of 2^-53."""
        return (self._u64(n) >> np.uint64(11)).astype(np.float64) * 2.0**-53

    def uniform(self, n: int, lo: float, hi: float) -> np.ndarray:
        return lo + (hi - lo) * self.unit(n)

    def bits(self, n: int) -> np.ndarray:
        """Random bit patterns: every exponent, subnormals, infinities and NaNs."""
        return self._u64(n).view(np.float64)

    def logmag(self, n: int, e_lo: int, e_hi: int, signed: bool = True) -> np.ndarray:
        """Magnitudes 2^e (1 + m), e uniform in [e_lo, e_hi) (ldexp, exact), random signs."""
        e = np.floor(self.uniform(n, e_lo, e_hi)).astype(np.int64)
        x = np.ldexp(1.0 + self.unit(n), e)
        if signed:
            x = np.where(self.unit(n) < 0.5, -x, x)
        return x

    def neighbours(self, centres: np.ndarray, ulps: int = 3) -> np.ndarray:
        """Each centre and its neighbours up to ``ulps`` units in the last place."""
        c = np.asarray(centres, dtype=np.float64).view(np.int64)
        return np.concatenate([(c + d).view(np.float64) for d in range(-ulps, ulps + 1)])


SPECIAL = np.array(
    [
        0.0,
        -0.0,
        np.inf,
        -np.inf,
        np.nan,
        5e-324,
        -5e-324,
        2.2250738585072014e-308,
        -2.2250738585072014e-308,
        2.225073858507201e-308,
        1.7976931348623157e308,
        -1.7976931348623157e308,
        1.0,
        -1.0,
        0.5,
        -0.5,
        2.0,
        -2.0,
        3.0,
        -3.0,
        0.25,
        10.0,
        -10.0,
        math.pi,
        -math.pi,
        math.pi / 2,
        -math.pi / 2,
        math.pi / 4,
        -math.pi / 4,
        math.e,
        1e-300,
        -1e-300,
        1e300,
        -1e300,
        2.0**-28,
        2.0**-54,
        2.0**31,
        2.0**53,
        2.0**64,
        22.0,
        709.782712893384,
        -745.1332191019411,
        710.4758600739439,
        0.6931471805599453,
    ]
)


_TRIG_HARD = np.array(
    [
        float.fromhex("0x1.6ac5b262ca1ffp+849"),  # 6381956970095103 2^797, closest to a multiple
        float.fromhex("0x1.921fb54442d18p+0"),
        float.fromhex("0x1.2d97c7f3321d2p+1"),  # pi/2, 3pi/4
        float.fromhex("0x1.921fb54442d18p+19"),
        float.fromhex("0x1.921fb54442d18p+20"),  # 2^19 pi/2
        float.fromhex("0x1.921fb54442d18p+1"),
        float.fromhex("0x1.921fb54442d18p+2"),
        float.fromhex("0x1.921fb54442d18p+5"),
        1e22,
        5.319372648326541e255,
        1.0e300,
        1.7e308,
    ]
)
"""Inputs hard for the argument reduction (the first is Kahan and McDonald's closest double to
a multiple of pi/2) and the boundaries of its three paths."""


def _trig(s: _Stream, n: int) -> np.ndarray:
    k = np.floor(s.uniform(n // 16, 1, 2.0e6))
    return np.concatenate(
        [
            s.uniform(n // 4, -8.0, 8.0),
            s.uniform(n // 8, -1e3, 1e3),
            s.logmag(n // 8, -40, 20),
            s.logmag(n // 16, 19, 21),  # medium/large-path boundary
            s.logmag(n // 8, 20, 1024),
            s.neighbours(k * (math.pi / 2), 2)[: n // 8],
            s.neighbours(np.arange(1, 200) * (math.pi / 4), 1),
            s.bits(n // 16),
            s.neighbours(np.concatenate([_TRIG_HARD, -_TRIG_HARD]), 8),
        ]
    )


def _unary(name: str, s: _Stream, n: int) -> np.ndarray:
    if name in ("sin", "cos", "tan"):
        x = _trig(s, n)
    elif name in ("asin", "acos"):
        x = np.concatenate(
            [
                s.uniform(n // 2, -1.0, 1.0),
                s.logmag(n // 8, -60, 0),
                s.neighbours([0.5, -0.5, 0.975, -0.975, 1.0, -1.0], 20),
                1.0 - s.logmag(n // 8, -53, -10, signed=False),
                -1.0 + s.logmag(n // 8, -53, -10, signed=False),
                s.bits(n // 16),
            ]
        )
    elif name == "atan":
        x = np.concatenate(
            [
                s.uniform(n // 4, -4.0, 4.0),
                s.logmag(n // 2, -40, 80),
                s.neighbours([0.4375, 0.6875, 1.1875, 2.4375, 2.0**66], 5),
                s.bits(n // 8),
            ]
        )
    elif name in ("exp", "expm1"):
        x = np.concatenate(
            [
                s.uniform(n // 4, -2.0, 2.0),
                s.uniform(n // 4, -760.0, 720.0),
                s.logmag(n // 4, -60, 3),
                s.uniform(n // 8, -40.0, 40.0),
                s.neighbours(
                    [
                        709.782712893384,
                        -745.1332191019411,
                        -708.3964185322641,
                        0.34657359027997264,
                        1.0397207708399179,
                        38.816242111356935,
                    ],
                    20,
                ),
                s.bits(n // 16),
            ]
        )
    elif name in ("log", "log10"):
        x = np.concatenate(
            [
                s.logmag(n // 2, -1074, 1024, signed=False),
                s.uniform(n // 4, 0.0, 4.0),
                1.0 + s.logmag(n // 8, -53, -1),
                s.neighbours(_POWERS_OF_TEN, 1),
                s.bits(n // 16),
            ]
        )
    elif name == "log1p":
        x = np.concatenate(
            [
                s.uniform(n // 4, -1.0, 1.0),
                s.logmag(n // 4, -60, 0),
                s.logmag(n // 4, 0, 1024, signed=False),
                -1.0 + s.logmag(n // 16, -53, -1, signed=False),
                s.neighbours([0.41421356237309503, -0.2928932188134524], 20),
                s.bits(n // 16),
            ]
        )
    elif name in ("sinh", "cosh"):
        x = np.concatenate(
            [
                s.uniform(n // 4, -3.0, 3.0),
                s.uniform(n // 4, -30.0, 30.0),
                s.uniform(n // 8, -715.0, 715.0),
                s.logmag(n // 8, -60, 0),
                s.neighbours([22.0, 709.782712893384, 710.4758600739439, 0.34657359027997264], 20),
                s.bits(n // 16),
            ]
        )
    elif name == "tanh":
        x = np.concatenate(
            [
                s.uniform(n // 2, -3.0, 3.0),
                s.uniform(n // 4, -25.0, 25.0),
                s.logmag(n // 8, -60, 0),
                s.neighbours([1.0, 22.0, 2.0**-55], 20),
                s.bits(n // 16),
            ]
        )
    elif name == "cbrt":
        x = np.concatenate(
            [s.logmag(n // 2, -1074, 1024), s.uniform(n // 4, -10.0, 10.0), s.bits(n // 8)]
        )
    elif name == "sqrt":
        x = np.concatenate([s.logmag(n // 8, -1074, 1024, signed=False), s.bits(n // 32)])
    else:
        raise ValueError(name)
    return np.concatenate([x, SPECIAL])


def _binary(name: str, s: _Stream, n: int) -> tuple[np.ndarray, np.ndarray]:
    sa, sb = np.meshgrid(SPECIAL, SPECIAL)
    if name == "atan2":
        a = np.concatenate(
            [
                s.logmag(n // 2, -40, 40),
                s.uniform(n // 4, -5.0, 5.0),
                s.logmag(n // 8, -1074, 1024),
                s.bits(n // 16),
            ]
        )
        b = np.concatenate(
            [
                s.logmag(n // 2, -40, 40),
                s.uniform(n // 4, -5.0, 5.0),
                s.logmag(n // 8, -1074, 1024),
                s.bits(n // 16),
            ]
        )
    elif name == "pow":
        m = n // 8
        a = np.concatenate(
            [
                s.logmag(2 * m, -20, 20, signed=False),
                s.uniform(m, 0.0, 3.0),
                -s.logmag(m, -10, 10, signed=False),
                1.0 + s.logmag(m, -40, -18),
                s.logmag(m, -1074, 1024, signed=False),
                s.bits(m // 2),
                s.uniform(m, 0.5, 2.0),
            ]
        )
        b = np.concatenate(
            [
                s.uniform(2 * m, -60.0, 60.0),
                s.uniform(m, -800.0, 800.0),
                np.floor(s.uniform(m, -60.0, 60.0)),
                s.logmag(m, 25, 70),
                s.uniform(m, -1.2, 1.2),
                s.bits(m // 2),
                s.uniform(m, -1500.0, 1500.0),
            ]
        )
    elif name == "hypot":
        a = np.concatenate(
            [
                s.logmag(n // 2, -60, 60),
                s.logmag(n // 4, -1074, 1024),
                s.uniform(n // 8, -10.0, 10.0),
                s.bits(n // 16),
            ]
        )
        b = np.concatenate(
            [
                s.logmag(n // 2, -60, 60),
                s.logmag(n // 4, -1074, 1024),
                s.uniform(n // 8, -10.0, 10.0),
                s.bits(n // 16),
            ]
        )
        b[: n // 8] = a[: n // 8] * s.uniform(n // 8, 0.0, 1.0)  # comparable sizes
    else:
        raise ValueError(name)
    return np.concatenate([a, sa.ravel()]), np.concatenate([b, sb.ravel()])


_POWERS_OF_TEN = np.array([float(f"1e{k}") for k in range(-300, 301, 7)])
"""10^k, correctly rounded (Python's decimal parsing): numpy's ``10.0 ** k`` is the CPU's pow,
whose AVX-512 kernel is 1 ulp off at five of these points, so the inputs changed by machine."""


def reference_inputs() -> dict[str, tuple[np.ndarray, ...]]:
    """The argument vectors of the reference set, by function name."""
    out: dict[str, tuple[np.ndarray, ...]] = {}
    for seed, name in enumerate(UNARY + BINARY):
        s = _Stream(seed + 1)
        if name in BINARY:
            out[name] = _binary(name, s, PER_FUNCTION // 2)
        else:
            out[name] = (_unary(name, s, PER_FUNCTION),)
    return out


def _digest(args: tuple[np.ndarray, ...]) -> str:
    h = hashlib.sha256()
    for a in args:
        h.update(np.ascontiguousarray(a, dtype="<f8").tobytes())
    return h.hexdigest()


def regenerate(class_dir: str) -> None:
    """Run StrictRef (compiled into ``class_dir``) on every input vector; write :data:`DATA`."""
    import tempfile

    arrays = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, args in reference_inputs().items():
            inp = Path(tmp) / f"{name}.in"
            res = Path(tmp) / f"{name}.out"
            np.stack(args, axis=-1).astype("<f8").tofile(inp)
            subprocess.run(
                ["java", "-cp", class_dir, "StrictRef", name, str(inp), str(res)], check=True
            )
            arrays[name] = np.fromfile(res, dtype="<u8")
            arrays[name + "__sha256"] = np.array(_digest(args))
    DATA.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(DATA, **arrays)


# --------------------------------------------------------------------------------------------
# tests


def _fd():
    from datagen.physics import fdlibm

    return fdlibm


@pytest.fixture(scope="module")
def reference():
    with np.load(DATA) as data:
        return {key: data[key] for key in data.files}


def _mismatches(got: np.ndarray, expected_bits: np.ndarray) -> np.ndarray:
    """Indices where got's bits differ from the expected ones (any NaN matches any NaN)."""
    got_bits = np.ascontiguousarray(got, dtype=np.float64).view(np.uint64)
    expected = expected_bits.view(np.float64)
    both_nan = np.isnan(got) & np.isnan(expected)
    return np.flatnonzero((got_bits != expected_bits) & ~both_nan)


@pytest.mark.parametrize("name", UNARY + BINARY)
def test_bits_are_strictmath(name, reference):
    fd = _fd()
    args = reference_inputs()[name]
    assert str(reference[name + "__sha256"]) == _digest(args), (
        "reference_inputs() changed: regenerate the reference file (see module docstring)"
    )
    expected = reference[name]
    got = getattr(fd, name + "_array")(*args)
    bad = _mismatches(got, expected)
    shown = [
        (
            tuple(float(a[i]).hex() for a in args),
            float(got[i]).hex(),
            float(expected[i : i + 1].view(np.float64)[0]).hex(),
        )
        for i in bad[:5]
    ]
    assert bad.size == 0, f"{bad.size} of {expected.size} differ, e.g. {shown}"


@pytest.mark.parametrize("name", UNARY + BINARY)
def test_scalar_functions_match_the_ufuncs(name, reference):
    """The njit scalar functions (called from Python here) give the ufuncs' bits."""
    fd = _fd()
    args = tuple(a[::97] for a in reference_inputs()[name])
    scalar = getattr(fd, name)
    got = np.array([scalar(*(float(a[i]) for a in args)) for i in range(args[0].size)])
    bad = _mismatches(got, np.ascontiguousarray(reference[name][::97]))
    assert bad.size == 0


def _ulps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b| in units in the last place (ordered-integer distance of the bit patterns)."""

    def ordered(v):
        i = np.ascontiguousarray(v, dtype=np.float64).view(np.int64)
        return np.where(i < 0, np.int64(-0x8000000000000000) - i, i)

    return np.abs(ordered(a) - ordered(b))


# (function, numpy-free generator of arguments, math reference); sinh/cosh/tanh/pow are
# compared on ranges away from overflow.
_SANITY = {
    "sin": (lambda r: (r.uniform(-1e4, 1e4, 20_000),), math.sin),
    "cos": (lambda r: (r.uniform(-1e4, 1e4, 20_000),), math.cos),
    "tan": (lambda r: (r.uniform(-1e3, 1e3, 20_000),), math.tan),
    "asin": (lambda r: (r.uniform(-1, 1, 20_000),), math.asin),
    "acos": (lambda r: (r.uniform(-1, 1, 20_000),), math.acos),
    "atan": (
        lambda r: (np.ldexp(r.uniform(-1, 1, 20_000), r.integers(-30, 30, 20_000)),),
        math.atan,
    ),
    "exp": (lambda r: (r.uniform(-740, 709, 20_000),), math.exp),
    "expm1": (lambda r: (r.uniform(-40, 40, 20_000),), math.expm1),
    "log": (
        lambda r: (np.ldexp(r.uniform(0.5, 1, 20_000), r.integers(-1000, 1000, 20_000)),),
        math.log,
    ),
    "log10": (
        lambda r: (np.ldexp(r.uniform(0.5, 1, 20_000), r.integers(-1000, 1000, 20_000)),),
        math.log10,
    ),
    "log1p": (lambda r: (r.uniform(-0.999, 10, 20_000),), math.log1p),
    "sinh": (lambda r: (r.uniform(-700, 700, 20_000),), math.sinh),
    "cosh": (lambda r: (r.uniform(-700, 700, 20_000),), math.cosh),
    "tanh": (lambda r: (r.uniform(-20, 20, 20_000),), math.tanh),
    "cbrt": (
        lambda r: (np.ldexp(r.uniform(-1, 1, 20_000), r.integers(-1000, 1000, 20_000)),),
        math.cbrt,
    ),
    "atan2": (lambda r: (r.uniform(-5, 5, 20_000), r.uniform(-5, 5, 20_000)), math.atan2),
    "pow": (lambda r: (r.uniform(0, 10, 20_000), r.uniform(-50, 50, 20_000)), math.pow),
    "hypot": (
        lambda r: (
            np.ldexp(r.uniform(-1, 1, 20_000), r.integers(-500, 500, 20_000)),
            np.ldexp(r.uniform(-1, 1, 20_000), r.integers(-500, 500, 20_000)),
        ),
        math.hypot,
    ),
}


_LIBM_SLACK = {"cbrt": 3, "log10": 2}
"""Where glibc itself is off by more than 1 ULP (measured against 200-bit mpmath on this
sample: glibc cbrt 2.94 ULP, log10 1.33 ULP; fdlibm 0.66 and 0.67 ULP, see
:func:`test_cbrt_and_log10_are_within_one_ulp_of_the_truth`)."""


@pytest.mark.parametrize("name", sorted(_SANITY))
def test_within_one_ulp_of_the_platform_libm(name):
    """Independent of Java: within 1 ULP of math.* (glibc) on a large random sample."""
    fd = _fd()
    make, ref = _SANITY[name]
    args = make(np.random.default_rng(12345))
    got = getattr(fd, name + "_array")(*args)
    expected = np.array([ref(*(float(a[i]) for a in args)) for i in range(args[0].size)])
    assert _ulps(got, expected).max() <= _LIBM_SLACK.get(name, 1)


def test_cbrt_and_log10_are_within_one_ulp_of_the_truth():
    mpmath = pytest.importorskip("mpmath")
    fd = _fd()
    rng = np.random.default_rng(7)
    x = np.ldexp(rng.uniform(0.5, 1.0, 1500), rng.integers(-1000, 1000, 1500))
    with mpmath.workprec(200):
        for name, truth in (("cbrt", mpmath.cbrt), ("log10", mpmath.log10)):
            got = getattr(fd, name + "_array")(x)
            for v, r in zip(x, got):
                t = truth(mpmath.mpf(float(v)))
                assert abs(mpmath.mpf(float(r)) - t) < math.ulp(float(t)), (name, v)


@pytest.mark.parametrize("name", ["exp", "log"])
def test_branch_free_forms_are_the_fdlibm_code(name):
    """exp and log are written with selects instead of branches (so that their ufunc loops
    vectorise); on 3 million inputs of every kind they give the bits of the literal ports."""
    import numba

    fd = _fd()
    literal = numba.vectorize(["float64(float64)"])(getattr(fd, f"_{name}_fdlibm").py_func)
    rng = np.random.default_rng(2024)
    n = 500_000
    for x in (
        rng.integers(-(2**63), 2**63 - 1, n, dtype=np.int64).view(np.float64),
        rng.uniform(-800.0, 800.0, n),
        rng.uniform(0.0, 3.0, n),
        np.ldexp(rng.uniform(-1.0, 1.0, n), rng.integers(-1074, 12, n)),
        np.ldexp(rng.uniform(0.5, 1.0, n), rng.integers(-1074, 1025, n)),
        1.0 + np.ldexp(rng.uniform(-1.0, 1.0, n), rng.integers(-60, 0, n)),
    ):
        got = getattr(fd, name + "_array")(x)
        bad = _mismatches(got, literal(x).view(np.uint64))
        assert bad.size == 0, [float(v).hex() for v in x[bad[:5]]]


def test_trig_accepts_the_full_range():
    """The Payne-Hanek reduction: sin^2 + cos^2 = 1 and sin(2^k pi-ish) stays in [-1, 1]."""
    fd = _fd()
    x = np.ldexp(1.0 + np.linspace(0.0, 1.0, 1001), np.arange(1001) % 1000 + 20)
    s, c = fd.sin_array(x), fd.cos_array(x)
    assert np.all(np.isfinite(s)) and np.all(np.abs(s * s + c * c - 1.0) < 1e-15)
    assert np.isnan(fd.sin(np.inf)) and np.isnan(fd.cos(-np.inf)) and np.isnan(fd.tan(np.nan))


def test_array_api_shapes_and_scalars():
    fd = _fd()
    x = np.linspace(-3, 3, 24).reshape(2, 3, 4)
    assert fd.sin_array(x).shape == (2, 3, 4) and fd.sin_array(x).dtype == np.float64
    assert fd.sin_array(x[:, ::2, 1:]).tolist() == [
        [[fd.sin(float(v)) for v in row] for row in plane] for plane in x[:, ::2, 1:]
    ]
    assert fd.exp_array(1.0) == fd.exp(1.0) and fd.exp_array(2) == fd.exp(2.0)
    assert fd.pow_array(2.0, np.arange(4)).tolist() == [1.0, 2.0, 4.0, 8.0]
    assert fd.atan2_array(x, 1.5).shape == x.shape


_REPRO = """
import hashlib, json, sys
import numpy as np
from datagen.physics import fdlibm as fd
x = np.concatenate([np.linspace(-50.0, 50.0, 4001), np.ldexp(1.37, np.arange(-60, 1000, 7)),
                    np.linspace(0.001, 3.0, 999)])
y = np.linspace(-7.0, 7.0, x.size)
h = hashlib.sha256()
names = {unary!r}
for name in names:
    h.update(getattr(fd, name + "_array")(x).tobytes())
for name in ("atan2", "pow", "hypot"):
    h.update(getattr(fd, name + "_array")(x if name != "pow" else np.abs(x), y).tobytes())
print(h.hexdigest())
"""


def test_same_bits_on_a_generic_cpu_without_fma(tmp_path):
    """A fresh process compiled for a generic x86-64 CPU, glibc's FMA/AVX2 variants off, and a
    fresh numba cache gives the bits of this process."""
    code = _REPRO.format(unary=UNARY)
    root = Path(__file__).resolve().parents[2]
    here = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=root, check=True
    ).stdout.split()[-1]
    env = {
        **os.environ,
        "NUMBA_CPU_NAME": "generic",
        "NUMBA_CACHE_DIR": str(tmp_path / "c"),
        "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA",
    }
    generic = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=root, env=env, check=True
    ).stdout.split()[-1]
    # and the parent process itself
    ns: dict = {}
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        exec(compile(code, "<repro>", "exec"), ns)
    assert generic == here == buf.getvalue().split()[-1]
    json.dumps(generic)


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--regenerate":
        regenerate(sys.argv[2])
    else:
        print(__doc__)
