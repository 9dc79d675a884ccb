"""Generalized forces of the nonlinear bushings of
crates/mechanics/tests/data/bushings.osim at 20 random states, by OpenSim.

Writes crates/mechanics/tests/data/bushings_opensim.csv, the reference of
crates/mechanics/tests/bushing_opensim.rs: per state the coordinates (rad,
m), their speeds, and per coordinate the generalized force of each bushing,
`Q = tau(bushing off) - tau(bushing on)` from OpenSim's
InverseDynamicsSolver at zero accelerations (gravity and velocity terms
cancel). Run with OpenSim 4.6's Python in a temporary folder (OpenSim
writes opensim.log into the working directory):

    cd $(mktemp -d) && python .../tools/bushing/opensim_reference.py REPO
"""

import os
import random
import sys

import opensim as osim

root = sys.argv[1]
data = os.path.join(root, "crates", "mechanics", "tests", "data")
model = osim.Model(os.path.join(data, "bushings.osim"))
state = model.initSystem()
coords = [model.getCoordinateSet().get(i) for i in range(model.getNumCoordinates())]
names = [c.getName() for c in coords]
forces = [model.getForceSet().get(i) for i in range(model.getForceSet().getSize())]
solver = osim.InverseDynamicsSolver(model)
rng = random.Random(20261221)


def tau(enabled):
    for f, on in zip(forces, enabled):
        f.setAppliesForce(state, on)
    model.realizeVelocity(state)
    udot = osim.Vector(state.getNU(), 0.0)
    t = solver.solve(state, udot)
    return [t.get(i) for i in range(t.size())]


rows = []
for k in range(20):
    q = []
    for c in coords:
        rotational = c.getMotionType() == osim.Coordinate.Rotational
        q.append(rng.uniform(-0.6, 0.6) if rotational else rng.uniform(-0.1, 0.1))
    u = [rng.uniform(-1.0, 1.0) for _ in coords]
    for c, v, w in zip(coords, q, u):
        c.setValue(state, v, False)
        c.setSpeedValue(state, w)
    off = tau([False] * len(forces))
    per_force = []
    for i in range(len(forces)):
        on = tau([j == i for j in range(len(forces))])
        per_force.append([a - b for a, b in zip(off, on)])
    rows.append(q + u + [x for f in per_force for x in f])

header = names + [f"{n}_u" for n in names] + [
    f"{f.getName()}:{n}" for f in forces for n in names]
out = os.path.join(data, "bushings_opensim.csv")
with open(out, "w") as fh:
    fh.write(",".join(header) + "\n")
    for r in rows:
        fh.write(",".join(repr(x) for x in r) + "\n")
print(f"wrote {out}: {len(rows)} states, {len(forces)} bushings")
