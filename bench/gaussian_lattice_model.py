"""1-D model of pair slm/conduction's lattice sums under a surface source.

The Gaussian-conduction case heats a flat-topped cubic lattice with a beam much wider
than dx, so near the axis the problem is 1-D in depth. This script sums the 3-D SPH
Laplacian (cubic spline, h = 1.5 dx, eta = 0.1 h) over each lattice layer, adds the
mirror images of `surface image`, deposits the Beer-Lambert shares of each layer and
integrates in time. It compares the layer temperatures with a fine finite-difference
solution of the continuum problem, and does the same with the three-point stencil.
Usage: python bench/gaussian_lattice_model.py  (about 40 s; doc/verification.md). It
also gives the top layer's error for other kernel widths h/dx.
"""

import numpy as np


def layer_sums(hfac=1.5):
    """Coupling of a particle to one lattice layer D layers away, in units k/dx^2."""
    h = hfac
    eta2 = (0.1 * h) ** 2
    sigma = 1.0 / (np.pi * h ** 3)
    g = {}
    n = int(np.ceil(2 * h))
    for D in range(1, n + 1):
        s = 0.0
        for a in range(-n, n + 1):
            for b in range(-n, n + 1):
                r = np.sqrt(a * a + b * b + D * D)
                q = r / h
                if q >= 2:
                    continue
                dw = sigma / h * (-3 * q + 2.25 * q * q if q < 1 else -0.75 * (2 - q) ** 2)
                s += -2 * dw * r / (r * r + eta2)
        g[D] = s
    return g


def operator(g, n):
    """Conduction matrix of n layers below a free surface, with mirror images."""
    M = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            if 0 < abs(i - j) in g:
                M[i, j] += g[abs(i - j)]
            if i + j + 1 in g:  # the image of layer j lies i + j + 1 layers from i
                M[i, j] += g[i + j + 1]
    return M - np.diag(M.sum(1))


def beer_lambert_shares(alpha_dx, n):
    k = np.arange(n)
    return np.exp(-alpha_dx * k) - np.exp(-alpha_dx * (k + 1))


def continuum(times, alpha_dx, n, refine=20):
    """Layer-centre temperatures of the continuum problem (unit flux, k = rho c = dx = 1)."""
    dz = 1.0 / refine
    z = (np.arange(n * refine) + 0.5) * dz
    src = (np.exp(-alpha_dx * (z - dz / 2)) - np.exp(-alpha_dx * (z + dz / 2))) / dz
    T = np.zeros_like(z)
    dt, t, out = 0.25 * dz * dz, 0.0, []
    for te in times:
        while t < te - 1e-12:
            lap = np.empty_like(T)
            lap[1:-1] = T[2:] - 2 * T[1:-1] + T[:-2]
            lap[0], lap[-1] = T[1] - T[0], T[-2] - T[-1]
            T += dt * (lap / dz ** 2 + src)
            t += dt
        out.append(np.interp(np.arange(4) + 0.5, z, T))
    return np.array(out)


def lattice(M, shares, times):
    T = np.zeros(M.shape[0])
    dt, t, out = 0.02, 0.0, []
    for te in times:
        while t < te - 1e-12:
            T += dt * (M @ T + shares)
            t += dt
        out.append(T[:4].copy())
    return np.array(out)


def errors(stencil="sph", alpha_dx=2.5, times=(0.6, 1.2, 1.8, 3.0, 6.0, 12.0, 18.0), n=60,
           hfac=1.5):
    """Relative error of the first four layers at each time (times in dx^2/kappa);
    stencil 'sph' with h = hfac dx, or 'three-point'."""
    g = layer_sums(hfac) if stencil == "sph" else {1: 1.0}
    M = operator(g, n)
    return lattice(M, beer_lambert_shares(alpha_dx, n), times) / continuum(times, alpha_dx, n) - 1


if __name__ == "__main__":
    g = layer_sums()
    print("layer sums", {D: round(v, 4) for D, v in g.items()},
          "second moment", round(sum(v * D * D for D, v in g.items()), 4),
          "k^4 coefficient", round(sum(v * D ** 4 for D, v in g.items()) / 12, 4),
          "(three-point stencil 0.0833)")
    times = (0.6, 1.2, 1.8, 3.0, 6.0, 12.0, 18.0)
    for stencil in ("sph", "three-point"):
        print(stencil, "relative error of layers 1-4; t in dx^2/kappa (0.166 ms at dx = 25 um)")
        for t, e in zip(times, errors(stencil, times=times)):
            print(f"  t = {t:5.1f}", " ".join(f"{v:+.4f}" for v in e))
    print("top layer against h/dx: second moment, k^4 coefficient, worst error")
    for hfac in (1.0, 1.1, 1.2, 1.3, 1.5):
        g = layer_sums(hfac)
        e = errors(times=times, hfac=hfac)[:, 0]
        print(f"  h = {hfac} dx: {sum(v * D * D for D, v in g.items()):.4f} "
              f"{sum(v * D ** 4 for D, v in g.items()) / 12:.4f} {e[np.argmax(np.abs(e))]:+.4f}")
