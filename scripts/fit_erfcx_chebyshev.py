#!/usr/bin/python3
"""Chebyshev coefficients of (1 + sqrt(pi) x) erfcx(x), erfcx(x) = exp(x^2) erfc(x), on x in [0, 26] in the variable y = (x - K) / (x + K),
K = 4, for src/integrate/erfc_vectorisable.h. y runs over [-1, y_max], y_max = (26 - K) / (26 + K); that interval
is mapped to u in [-1, 1]. The series is truncated where every later coefficient is below 2e-18 (the function is
in [1, 1.2], so the truncation is < 1e-17 relative). Needs mpmath (Debian python3-mpmath)."""
import mpmath as mp

mp.mp.dps = 40
K = mp.mpf(4)
X_MAX = mp.mpf(26)
N = 120


def erfcx(x):
    return mp.exp(x * x) * mp.erfc(x)


def flat(x):
    # (1 + sqrt(pi) x) erfcx(x): 1 at 0, -> 1 at infinity, <= 1.2 between: the series' rounding stays relative.
    return (1 + mp.sqrt(mp.pi) * x) * erfcx(x)


lo, hi = mp.mpf(-1), (X_MAX - K) / (X_MAX + K)
nodes = [mp.cos(mp.pi * (j + mp.mpf(1) / 2) / N) for j in range(N)]
vals = [flat(K * (1 + y) / (1 - y)) for y in ((hi + lo) / 2 + (hi - lo) / 2 * u for u in nodes)]
coeffs = []
for k in range(N):
    s = sum(vals[j] * mp.cos(mp.pi * k * (j + mp.mpf(1) / 2) / N) for j in range(N))
    coeffs.append(2 * s / N)
coeffs[0] /= 2
degree = next(n for n in range(N) if max(abs(c) for c in coeffs[n + 1:n + 30]) < mp.mpf("2e-18"))
print(f"// K = {K}, y_max = (26 - K) / (26 + K) = {mp.nstr(hi, 20)}, degree {degree}")
print("constexpr double kErfcxChebyshev[] = {")
for c in coeffs[:degree + 1]:
    print(f"    {mp.nstr(c, 17, min_fixed=1, max_fixed=0)},")
print("};")
