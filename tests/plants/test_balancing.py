"""The one balancing routine: a diagonal similarity (gebal: powers of two, so applying it is
exact; TB01ID: powers of ten, applied to rounding), eigenvalues kept, and a badly scaled
matrix back with comparable rows and columns."""
import numpy as np

from plants.numerics.balancing import balance_matrix, balance_system, similar


def _badly_scaled(n=8, seed=0):
    rng = np.random.default_rng(seed)
    D = np.diag(10.0 ** rng.uniform(-6, 6, n))
    A0 = rng.standard_normal((n, n))
    return D @ A0 @ np.linalg.inv(D), rng.standard_normal((n, 2)), rng.standard_normal((3, n))


def test_scalings_and_their_application():
    """gebal's factors are powers of two, so similar() is exact (A·s/s recovers A bit for
    bit); TB01ID's are powers of ten (SLICOT's base), and similar() reproduces its own
    scaled matrices to 4 ulp of their largest entry."""
    A, B, C = _badly_scaled()
    s = balance_matrix(A)
    assert np.array_equal(np.exp2(np.round(np.log2(s))), s)
    Ab, Bb, Cb = similar(A, B, C, s)
    assert np.array_equal(similar(Ab, Bb, Cb, 1 / s)[0], A)
    As, Bs, Cs, t = balance_system(A, B, C)
    assert np.allclose(np.log10(t), np.round(np.log10(t)), atol=1e-12)
    for got, want in zip(similar(A, B, C, t), (As, Bs, Cs)):
        assert np.abs(got - want).max() <= 4 * np.finfo(float).eps * np.abs(want).max()


def test_balancing_keeps_eigenvalues_and_evens_out_the_norms():
    """Row and column norms of a matrix spread over 1e±12 come within a factor 40 of each
    other after gebal (its radix-2 steps stop within a small factor of equal norms); the
    eigenvalues agree to 1e-9 relative."""
    A, B, C = _badly_scaled()
    Ab, _, _ = similar(A, B, C, balance_matrix(A))
    off = Ab - np.diag(np.diag(Ab))
    ratio = np.linalg.norm(off, axis=0) / np.linalg.norm(off, axis=1)
    assert ratio.max() / ratio.min() < 40
    a, b = np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(np.linalg.eigvals(Ab))
    assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(a).max())
