#!/usr/bin/env python3
"""2D potential flow of the floating block of Qiu, Liu & Han 2017 (block 49 x 24 mm, 800.52 kg/m^3,
tank 150 mm wide, 52 mm of water): the reference the floating-block tests in tests/bodies.rs are
read against, computed here (not a published figure).

Inviscid, incompressible, 2D; finite volumes on a uniform grid (cell-centred potential); walls and
floor impermeable; the free surface linearised about the still level (d/dt phi_s = -g eta,
d/dt eta = dphi/dz); the body's geometry exact at each step (`rise`) or fixed at its floating
position (`heave`). The body's force: p = -rho dphi/dt - rho g z, with dphi/dt = psi0 + a psi1
(psi0: surface value -g eta, body at rest; psi1: surface 0, body accelerating at 1 m/s^2), so
that (m + m_a) a = net buoyancy + F(psi0), with m_a the instantaneous (infinite-frequency) added
mass. Quadratic terms (1/2 rho |grad phi|^2, the body's motion through the mesh) are left out.

Checks of the solver (`check`, 1 mm cells): a circle's added mass in a 0.6 m box comes out
2.92 kg/m against rho pi R^2 = 2.83 (R = 30 mm; the box adds a few %), the block's 2.55 against
DNV's 1.36 rho pi a^2 = 2.56; halving the grid or the time step changes the crossing times
below by less than 1 ms.

  python3 floating_block_potential_flow.py rise  [z0 = 0.0144]   # submerged rise from rest
  python3 floating_block_potential_flow.py heave [z0 = 0.040]    # floating block released at z0
  python3 floating_block_potential_flow.py check                  # the added-mass checks above

`heave` linearises about the floating position: it holds while the block pierces the surface
(released between about 39 and 47 mm); released at 36 mm the real block starts submerged.

Needs numpy and scipy (not part of the test run; the figures are quoted in tests/bodies.rs).
"""
import sys
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

RHO, G = 1000.0, 9.81
W, B, HB = 0.150, 0.049, 0.024          # tank width, block width and height (m)
MASS = 800.52 * B * HB                  # per unit depth (kg/m)
DX, DT = 0.0005, 0.0005


class Grid:
    """Fluid cells of the tank up to the still level `depth`, minus the cells inside `solid`;
    Dirichlet on the top faces of the columns in `open_top`."""

    def __init__(self, depth, solid_of, open_top_of, width=W):
        self.nx, self.nz = int(round(width / DX)), int(round(depth / DX))
        xc = (np.arange(self.nx) + 0.5) * DX
        zc = (np.arange(self.nz) + 0.5) * DX
        self.x, self.z = np.meshgrid(xc, zc, indexing="ij")
        solid = solid_of(self.x, self.z)
        fl = ~solid
        idx = -np.ones((self.nx, self.nz), int)
        idx[fl] = np.arange(fl.sum())
        n = int(fl.sum())
        rows, cols, vals = [], [], []
        for di, dj in [(1, 0), (0, 1)]:
            a = fl[: self.nx - di, : self.nz - dj] & fl[di:, dj:]
            ia, ib = idx[: self.nx - di, : self.nz - dj][a], idx[di:, dj:][a]
            rows.append(np.r_[ia, ib, ia, ib])
            cols.append(np.r_[ib, ia, ia, ib])
            vals.append(np.r_[-np.ones(2 * len(ia)), np.ones(2 * len(ia))])
        self.top = idx[open_top_of(xc), self.nz - 1]
        assert (self.top >= 0).all()
        rows.append(self.top)
        cols.append(self.top)
        vals.append(2.0 * np.ones(len(self.top)))
        if len(self.top) == 0:
            # A closed box: the potential is fixed up to a constant, which moves no force.
            rows.append([0])
            cols.append([0])
            vals.append([1.0])
        mat = sp.csc_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
        )
        self.lu = spl.splu(mat)
        # Fluid cells under the body's bottom faces and over its top faces.
        self.below = idx[:, :-1][fl[:, :-1] & solid[:, 1:]]
        self.above = idx[:, 1:][solid[:, :-1] & fl[:, 1:]]
        self.flux = np.zeros(n)
        self.flux[self.below] += DX
        self.flux[self.above] -= DX

    def solve(self, top_value, body_velocity):
        r = self.flux * body_velocity
        r[self.top] += 2.0 * top_value
        return self.lu.solve(r)

    def force(self, psi):
        """Vertical force of the pressure -rho psi on the body."""
        return -RHO * DX * (psi[self.below].sum() - psi[self.above].sum())


def run(grid_at, z0, eta0, restoring, t_end, stop=lambda z: False):
    """Integrates the body's heave; grid_at(z) gives the grid (rebuilt when it changes)."""
    grid, key = None, None
    z, v, t = z0, 0.0, 0.0
    eta, phis, out = None, None, []
    while t < t_end and not stop(z):
        k, g_new = grid_at(z)
        if k != key:
            grid, key = g_new(), k
            if eta is None:
                eta = np.full(len(grid.top), eta0)
                phis = np.zeros(len(grid.top))
        ma = -grid.force(grid.solve(np.zeros(len(grid.top)), 1.0))
        a = (restoring(z) + grid.force(grid.solve(-G * eta, 0.0))) / (MASS + ma)
        v += a * DT
        z += v * DT
        phi = grid.solve(phis, v)
        eta += (phis - phi[grid.top]) / (DX / 2) * DT
        phis += -G * eta * DT
        t += DT
        out.append((t, z, v, ma))
    return np.array(out)


def rise(z0):
    depth = 0.052
    buoyancy = RHO * G * B * HB - MASS * G

    def grid_at(z):
        k = int(np.floor((z - HB / 2) / DX * 2))
        solid = lambda x, zz: (np.abs(x - W / 2) < B / 2) & (np.abs(zz - z) < HB / 2)
        return k, lambda: Grid(depth, solid, lambda xc: np.ones(len(xc), bool))

    o = run(grid_at, z0, 0.0, lambda z: buoyancy, 0.6, stop=lambda z: z + HB / 2 > depth - 3 * DX)
    print(f"rise from rest at {z0 * 1e3:.1f} mm (added mass at start {o[0, 3]:.2f} kg/m, "
          f"initial acceleration {buoyancy / (MASS + o[0, 3]):.3f} m/s^2):")
    for c in [0.020, 0.030, 0.035, 0.038]:
        k = np.searchsorted(o[:, 1], c)
        if k < len(o):
            print(f"  {c * 1e3:.0f} mm at {o[k, 0]:.3f} s, {o[k, 2]:.3f} m/s")
    k = np.searchsorted(o[:, 0], 0.37)
    if k < len(o):
        print(f"  at 0.370 s: {o[k, 1] * 1e3:.1f} mm, rising at {o[k, 2]:.3f} m/s")


def check():
    """Added mass in a closed 0.6 m box (far walls) against known values."""
    box = 0.6
    closed = lambda xc: np.zeros(len(xc), bool)
    circle = lambda x, z: (x - box / 2) ** 2 + (z - box / 2) ** 2 < 0.03**2
    block = lambda x, z: (np.abs(x - box / 2) < B / 2) & (np.abs(z - box / 2) < HB / 2)
    global DX
    DX, dx = 0.001, DX
    for name, solid, known in [
        ("circle R = 30 mm", circle, f"rho pi R^2 = {RHO * np.pi * 0.03**2:.3f}"),
        ("block 49 x 24 mm", block, f"DNV 1.36 rho pi a^2 = {1.36 * RHO * np.pi * 0.0245**2:.3f}"),
    ]:
        g = Grid(box, solid, closed, width=box)
        print(f"{name}: added mass {-g.force(g.solve(np.zeros(0), 1.0)):.3f} kg/m ({known})")
    DX = dx


def heave(z0):
    # Floating equilibrium (area balance): level 50.44 mm, bottom 31.23 mm, centre 43.2 mm; on
    # this grid the level is 50.5 mm and the bottom 31.0 mm.
    level, bottom, z_eq = 0.0505, 0.0310, 0.0432
    inside = lambda xc: np.abs(xc - W / 2) < B / 2
    solid = lambda x, zz: inside(x[:, 0])[:, None] & (zz > bottom)
    grid = lambda z: (0, lambda: Grid(level, solid, lambda xc: ~inside(xc)))
    dz0 = z0 - z_eq
    # Held at z0 the body has raised (or lowered) the level outside it by -B dz0 / (W - B).
    o = run(grid, dz0, -B * dz0 / (W - B), lambda dz: -RHO * G * B * dz, 1.2)
    z = o[:, 1] + z_eq
    peaks = [k for k in range(1, len(z) - 1) if z[k - 1] < z[k] >= z[k + 1]]
    troughs = [k for k in range(1, len(z) - 1) if z[k - 1] > z[k] <= z[k + 1]]
    print(f"heave released at {z0 * 1e3:.1f} mm (added mass {o[0, 3]:.2f} kg/m):")
    for name, ks in [("maxima", peaks), ("minima", troughs)]:
        print(f"  {name}", ", ".join(f"{o[k, 0]:.3f} s {z[k] * 1e3:.2f} mm" for k in ks))


if __name__ == "__main__":
    mode = sys.argv[1] if len(sys.argv) > 1 else "rise"
    if mode == "rise":
        rise(float(sys.argv[2]) if len(sys.argv) > 2 else 0.0144)
    elif mode == "check":
        check()
    elif mode == "heave":
        heave(float(sys.argv[2]) if len(sys.argv) > 2 else 0.040)
    else:
        sys.exit(f"unknown mode {mode!r}: rise or heave")
