"""The three candidate searches simulate the same dynamics (issue 2, "How it
is shown to work", first point).

On one initial state, `standard`, `generalized` (every scale, both
multiplicity policies, both event calendars) and `hgrid` (the recipe's
levels, forced levels and ratios, both crossing scans) must produce the same leading
collision sequence as `allpairs`: the same pairs in the same order, the same
times to 1e-12 relative.  Today they are bit-identical, because a collision
time is a pure function of the two disks' records (dynamics/sim.h,
invariant 1).

Each run is also checked on its own: its log is in time order and the
summary's sim_time is the time of its last collision.  That second check
matters: with lazy clocks a collision that the cell search finds late (after
a crossing, say) is still processed at its true, past, time, so the pair and
the time in the log can be right while the dynamics went backwards in time.

Scenes (hdmdpy/states.py, fixed seeds): monodisperse; one huge disk
(D = 25 among D = 0.49, ratio 51); large disks of D 1..12 grown into clusters
of touching disks among small ones (zero-time collision chains from t = 0);
log-normal sizes (median 1, sigma_g 1.45); log-normal in a rectangular box;
"linear": 40 large disks of D 1..10 among D 0.5 at area fraction 0.45 (many
large-large encounters, row 4 in small).  Every host rule (--hosts
symmetric, dense) runs with both crossing scans (full, forward) at several
scales: forward scans are only safe with symmetric visibility
(geometry/cells.c), so the symmetric rule is run with them at every scale.
Then hand-placed scenes with known answers.
"""
import math

import numpy as np
import pytest

from hdmdpy import enginerun, formats, states

NCOLL = 5000  # collisions compared per scene (the whole log)

SCENES = {
    "mono": lambda: states.mono(2000, 0.35, seed=101),
    "huge": lambda: states.huge(seed=102),          # D 25 among D 0.49, L = 60
    "touching": lambda: states.touching(seed=103),  # D 1..12 in contact + D 0.5
    "lognormal": lambda: states.lognormal(2000, seed=104, eta=0.3),
    "rectangular": lambda: states.lognormal(1500, seed=105, eta=0.35, aspect=1.03),
    "linear": lambda: _linear(seed=107),
}


def _linear(seed, L=60.0, eta=0.45):
    big = 0.5 * np.linspace(1.0, 10.0, 40)
    nsmall = int(round((eta * L * L - np.pi * np.sum(big ** 2)) / (np.pi * 0.25 ** 2)))
    x, y, r = states.insert(L, L, np.concatenate([big, np.full(nsmall, 0.25)]), seed)
    return states.make_state(L, L, x, y, r, seed=seed)

VARIANTS = {}
for cf, q in ((1, "calendar"), (1, "heap4"), (1.5, "calendar")):
    VARIANTS[f"standard-cf{cf}-{q}"] = ("standard", "--cell-factor", cf, "--queue", q)
SCALES = (0.5, 1, 1.7, 2, 3)
for sc in SCALES:
    for mult in ("dedup", "recheck"):
        for q in ("calendar", "heap4"):
            VARIANTS[f"generalized-s{sc}-{mult}-{q}"] = (
                "generalized", "--scale", sc, "--multiplicity", mult, "--queue", q)
# the host rules and crossing scans by name (whatever the defaults are): the
# symmetric rule with the paper's forward-only scans at every scale, the
# dense rule with both scans (forward is unsafe there in principle: its
# visibility is not symmetric; on these scenes it has not failed)
for sc in SCALES:
    VARIANTS[f"generalized-s{sc}-symmetric-forward"] = (
        "generalized", "--scale", sc, "--hosts", "symmetric", "--crossing-scan", "forward")
# large scaling factors (3 to 6 cells per unit length: the D = 25 disk of "huge"
# spans 150 cells at s = 6, lognormal disks up to ~30) on the polydisperse scenes
LARGE_SCALES = (4.5, 6)
for sc in LARGE_SCALES:
    VARIANTS[f"generalized-s{sc}-dedup-calendar"] = ("generalized", "--scale", sc)
    VARIANTS[f"generalized-s{sc}-recheck-heap4"] = ("generalized", "--scale", sc, "--multiplicity", "recheck",
                                                    "--queue", "heap4")
for sc in (1, 3):
    VARIANTS[f"generalized-s{sc}-symmetric-full"] = (
        "generalized", "--scale", sc, "--hosts", "symmetric", "--crossing-scan", "full")
    VARIANTS[f"generalized-s{sc}-symmetric-forward-recheck"] = (
        "generalized", "--scale", sc, "--hosts", "symmetric", "--crossing-scan", "forward",
        "--multiplicity", "recheck")
    for scan in ("full", "forward"):
        VARIANTS[f"generalized-s{sc}-dense-{scan}"] = (
            "generalized", "--scale", sc, "--hosts", "dense", "--crossing-scan", scan)

# hgrid (issue 12): the recipe's levels with forward (default) and full
# crossing scans, and levels / ratios forced (one level, two, a fine ratio
# with many levels, the heap calendar)
VARIANTS["hgrid"] = ("hgrid",)
VARIANTS["hgrid-full"] = ("hgrid", "--crossing-scan", "full")
VARIANTS["hgrid-L1"] = ("hgrid", "--levels", 1)
VARIANTS["hgrid-L2"] = ("hgrid", "--levels", 2)
VARIANTS["hgrid-r1.3-heap4"] = ("hgrid", "--level-ratio", 1.3, "--queue", "heap4")
VARIANTS["hgrid-L4-r3"] = ("hgrid", "--levels", 4, "--level-ratio", 3)

# the rectangular-box scene runs a subset (it is there for hx != hy)
RECT_VARIANTS = {"standard-cf1-calendar"} | {f"generalized-s{sc}-dedup-calendar" for sc in SCALES} \
    | {"generalized-s3-recheck-heap4"} | {f"generalized-s{sc}-symmetric-forward" for sc in SCALES} \
    | {"hgrid", "hgrid-full", "hgrid-L2"}


LARGE_S_VARIANTS = {v for v in VARIANTS if any(v.startswith(f"generalized-s{sc}-") for sc in LARGE_SCALES)}


def variants_of(scene):
    if scene == "rectangular":
        return RECT_VARIANTS | {f"generalized-s{sc}-dedup-calendar" for sc in LARGE_SCALES}
    if scene == "mono":
        return set(VARIANTS) - LARGE_S_VARIANTS
    return set(VARIANTS)


CASES = [(sc, v) for sc in SCENES for v in VARIANTS if v in variants_of(sc)]

_cache = {}


@pytest.fixture(scope="module")
def outdir(tmp_path_factory):
    return tmp_path_factory.mktemp("sequence")


def scene_runs(name, hdmd, outdir):
    """The reference and every variant of one scene (run two at a time)."""
    if name not in _cache:
        d = outdir / name
        d.mkdir()
        st = SCENES[name]()
        path = states.write(d / "state.xyz", st)
        jobs = {"allpairs": (hdmd, path, d, "allpairs", "allpairs", NCOLL)}
        for v, (method, *opts) in VARIANTS.items():
            if v in variants_of(name):
                jobs[v] = (hdmd, path, d, v, method, NCOLL, *opts)
        _cache[name] = (st, enginerun.run_many(jobs))
    return _cache[name]


@pytest.mark.parametrize("scene", list(SCENES))
def test_reference_is_consistent(scene, hdmd, outdir):
    st, runs = scene_runs(scene, hdmd, outdir)
    ref = enginerun.result(runs, "allpairs")
    enginerun.check_log_consistency(ref, NCOLL)
    assert ref.summary["n"] == st["n"]
    assert ref.summary["max_overlap"] <= 1e-9 * 2 * st["radius"].min()


@pytest.mark.parametrize("scene,variant", CASES, ids=[f"{a}-{b}" for a, b in CASES])
def test_same_sequence_as_allpairs(scene, variant, hdmd, outdir):
    st, runs = scene_runs(scene, hdmd, outdir)
    ref = enginerun.result(runs, "allpairs")
    got = enginerun.result(runs, variant)
    identical = enginerun.compare_logs(ref.log, got.log)
    enginerun.check_log_consistency(got, NCOLL)
    assert got.summary["max_overlap"] <= 1e-9 * 2 * st["radius"].min(), got.summary["max_overlap_pair"]
    print(f"{scene} {variant}: {NCOLL} collisions agree, {identical} bit-identical times; "
          f"cells {got.summary['cells_x']}x{got.summary['cells_y']}")


def test_scenes_are_what_they_claim():
    """The scenes exercise what the issue asks for."""
    h = SCENES["huge"]()
    d = 2 * h["radius"]
    assert d.max() / d.min() >= 50
    t = SCENES["touching"]()
    big = np.flatnonzero(t["radius"] >= 0.5)
    close = formats.close_pairs({**t, "radius": t["radius"]}, slack=1 + 1e-9)
    both_big = [p for p in close if p[0] in set(big) and p[1] in set(big)]
    assert len(both_big) >= 15, "touching scene: large disks in contact"
    assert 2 * t["radius"].max() >= 11.9
    li = SCENES["linear"]()
    assert np.sum(li["radius"] >= 0.5) == 40 and states.area_fraction(li) == pytest.approx(0.45, abs=0.01)
    ln = SCENES["lognormal"]()
    dd = 2 * ln["radius"]
    assert abs(np.median(dd) - 1) < 0.05 and abs(math.exp(np.std(np.log(dd))) - 1.45) < 0.05
    r = SCENES["rectangular"]()
    assert r["lx"] != r["ly"]


# ------------------------------------------------------- reset and root ---
@pytest.mark.parametrize("opts", [("--reset-every", 700), ("--root", "textbook")],
                         ids=["reset-every", "root-textbook"])
def test_same_sequence_with_options(opts, hdmd, tmp_path):
    """Options that change the arithmetic change it the same way in every
    method: allpairs with the option is the reference."""
    path = states.write(tmp_path / "s.xyz", states.lognormal(600, seed=106, eta=0.35))
    runs = {}
    for k, m in enumerate(["allpairs", "standard", "generalized", "generalized", "hgrid"]):
        name = m + str(k)
        extra = list(opts) + (["--scale", 3] if name == "generalized3" else [])
        runs[name] = enginerun.run(hdmd, path, tmp_path, name, m, 3000, *extra)
    for name in ("standard1", "generalized2", "generalized3", "hgrid4"):
        enginerun.compare_logs(runs["allpairs0"].log, runs[name].log)
        enginerun.check_log_consistency(runs[name], 3000)
    if opts[0] == "--reset-every":
        assert runs["generalized2"].summary["resets"] == 3000 // 700


@pytest.mark.parametrize("n", [9000, 40000], ids=["lookahead", "deep-lookahead"])
def test_large_systems_same_sequence_in_every_calendar(n, hdmd, tmp_path):
    """The scenes above have 2,000 disks, below the sizes where the event loop
    prefetches ahead (dynamics/events.c hdmd_sim_lookahead: from 8,192 disks,
    and from 32,768 the deep pipeline with 32 events a calendar bucket
    instead of four).  Prefetches are hints and the bucket width orders
    nothing, so at those sizes too the calendar must give the 4-ary heap's
    sequence, and the standard method the generalized one's, bit for bit."""
    path = states.write(tmp_path / "s.xyz", states.mono(n, 0.16, seed=108))
    runs = {name: enginerun.run(hdmd, path, tmp_path, name, m, 3000, *opts, dump=True)
            for name, m, opts in (("calendar", "generalized", ("--scale", 1)),
                                  ("heap4", "generalized", ("--scale", 1, "--queue", "heap4")),
                                  ("standard", "standard", ()))}
    for name in ("heap4", "standard"):
        assert runs[name].log.read_bytes() == runs["calendar"].log.read_bytes(), name
        assert runs[name].dump.read_bytes() == runs["calendar"].dump.read_bytes(), name
    enginerun.check_log_consistency(runs["calendar"], 3000)
    assert runs["calendar"].summary["n"] == n


def test_row_order_and_ids_do_not_matter(hdmd, tmp_path):
    """The same disks listed in another order with other ids give the same
    collisions (mapped back through the ids): the engine's internal order is
    its own business."""
    st = states.lognormal(800, seed=107, eta=0.35)
    st["id"] = 1000 + 7 * np.arange(st["n"])
    a = states.write(tmp_path / "a.xyz", st)
    perm = np.random.default_rng(5).permutation(st["n"])
    st2 = {k: (v[perm] if isinstance(v, np.ndarray) else v) for k, v in st.items()}
    b = states.write(tmp_path / "b.xyz", st2)
    ra = enginerun.run(hdmd, a, tmp_path, "a", "generalized", 3000)
    rb = enginerun.run(hdmd, b, tmp_path, "b", "generalized", 3000, dump=True)
    rc = enginerun.run(hdmd, b, tmp_path, "c", "allpairs", 3000)
    enginerun.compare_logs(ra.log, rb.log)
    enginerun.compare_logs(ra.log, rc.log)
    ids = set(st["id"].tolist())
    _t, p = ra.events()
    assert set(p.ravel().tolist()) <= ids
    d = formats.read_xyz(rb.dump)
    assert np.array_equal(d["id"], st2["id"]), "the dump keeps the input's rows and ids"


# ------------------------------------------------------ hand-placed scenes ---
ALL = [("allpairs",), ("standard",), ("generalized",), ("generalized", "--scale", 3),
       ("generalized", "--scale", 0.5), ("hgrid",), ("hgrid", "--levels", 3, "--level-ratio", 2)]


def run_all(hdmd, tmp_path, st, ncoll, methods=ALL, dump=True, timeout=60):
    path = states.write(tmp_path / "hand.xyz", st)
    out = []
    for k, (m, *opts) in enumerate(methods):
        # a run that missed a collision may fly on without colliding for ever
        # (--max-wall is only looked at between collisions): the timeout ends it
        out.append(enginerun.run(hdmd, path, tmp_path, f"r{k}", m, ncoll, *opts, dump=dump,
                                 timeout=timeout))
    return out


@pytest.mark.parametrize("d0,d1", [(1.0, 1.0), (1.0, 20.0), (0.5, 25.0), (12.0, 7.0)])
def test_head_on_collision_time_and_velocities(d0, d1, hdmd, tmp_path):
    """Two disks approaching along x: contact at gap / closing speed, then the
    elastic result v0' = ((m0 - m1) v0 + 2 m1 v1) / (m0 + m1)."""
    L = 60.0
    r0, r1 = d0 / 2, d1 / 2
    x0, x1 = 10.25, 10.25 + r0 + r1 + 3.0
    v0, v1 = 1.0, -0.5
    m0, m1 = d0 ** 3, d1 ** 3
    st = states.make_state(L, L, [x0, x1], [20.5, 20.5], [r0, r1], vx=[v0, v1], vy=[0, 0])
    # a far-away pair that collides later, so that the run can stop after
    # the head-on collision and one more
    st = _with_bystanders(st, t_hit=10.0)
    for r in run_all(hdmd, tmp_path, st, 1):
        t, p = r.events()
        assert tuple(p[0]) == (0, 1), r.args
        assert t[0] == pytest.approx(3.0 / 1.5, rel=1e-14), r.args
        d = formats.read_xyz(r.dump)
        assert d["vx"][0] == pytest.approx(((m0 - m1) * v0 + 2 * m1 * v1) / (m0 + m1), rel=1e-13, abs=1e-15)
        assert d["vx"][1] == pytest.approx(((m1 - m0) * v1 + 2 * m0 * v0) / (m0 + m1), rel=1e-13, abs=1e-15)
        assert d["vy"][0] == 0 and d["vy"][1] == 0
        assert d["time"] == t[0]


def _with_bystanders(st, t_hit, r=0.25):
    """Append two disks of radius r far from the rest that meet head-on at
    t_hit."""
    L = st["lx"]
    y = 0.75 * L
    gap = 2 * t_hit  # closing speed 2
    xs = [5.0, 5.0 + 2 * r + gap]
    out = {k: v for k, v in st.items()}
    for k, add in [("x", xs), ("y", [y, y]), ("vx", [1.0, -1.0]), ("vy", [0.0, 0.0]),
                   ("radius", [r, r]), ("mass", [(2 * r) ** 3] * 2)]:
        out[k] = np.concatenate([st[k], add])
    out["id"] = np.arange(len(out["x"]))
    out["n"] = len(out["x"])
    return out


@pytest.mark.parametrize("diams", [(1.0, 1.0, 1.0), (1.0, 1.0, 1.0, 1.0, 1.0), (1.0, 9.0, 1.0),
                                   (0.5, 3.0, 12.0, 3.0)],
                         ids=["3-equal", "5-equal", "small-large-small", "growing"])
def test_newtons_cradle_zero_time_collisions(diams, hdmd, tmp_path):
    """Disks in contact in a row, the first one flying in: the momentum goes
    down the row in zero-time successive binary collisions (paper sec. 3.1),
    never as a many-body collision."""
    L = 80.0
    r = np.array(diams) / 2
    xs = [20.0]
    for k in range(1, len(r)):
        xs.append(xs[-1] + r[k - 1] + r[k])     # exact contact
    xs = np.array(xs)
    xs[0] -= 1.0                               # the first one 1.0 away, at speed 1
    n = len(r)
    st = states.make_state(L, L, xs, np.full(n, 30.5), r, vx=[1.0] + [0.0] * (n - 1),
                           vy=np.zeros(n))
    ref = None
    for res in run_all(hdmd, tmp_path, st, n - 1):
        t, p = res.events()
        assert [tuple(q) for q in p] == [(k, k + 1) for k in range(n - 1)], res.args
        assert np.all(t == t[0]) and t[0] == pytest.approx(1.0, rel=1e-14), res.args
        d = formats.read_xyz(res.dump)
        m = st["mass"]
        # equal masses: the last one leaves with everything
        if len(set(diams)) == 1:
            assert d["vx"][-1] == pytest.approx(1.0, rel=1e-14)
            assert np.all(np.abs(d["vx"][:-1]) < 1e-14)
        p_tot = np.sum(m * d["vx"])
        assert p_tot == pytest.approx(m[0] * 1.0, rel=1e-13)
        assert 0.5 * np.sum(m * d["vx"] ** 2) == pytest.approx(0.5 * m[0], rel=1e-13)
        if ref is None:
            ref = res
        else:
            enginerun.compare_logs(ref.log, res.log)


# Was an engine bug (interior swallowing other large disks' hosts when R0 >
# ~1.5 cells); fixed by capping R0 at half a cell in the interior rule
# (geometry/cells.c).  Kept as a regression test.
@pytest.mark.parametrize("case", ["mono-scale5", "cradle-D2-scale3"])
def test_generalized_when_every_disk_is_large(case, hdmd, tmp_path):
    """Cells much smaller than the smallest disk (scale factor large enough
    that every disk takes the large path with R0 > 1.5 cells)."""
    if case == "mono-scale5":
        st, n, opts = states.mono(400, 0.35, seed=108), 2000, ("--scale", 5)
    else:
        r = np.full(4, 1.0)
        xs = 20.0 + 2.0 * np.arange(4)
        xs[0] -= 1.0
        st = states.make_state(80.0, 80.0, xs, np.full(4, 30.5), r, vx=[1.0, 0, 0, 0], vy=np.zeros(4))
        st = _with_bystanders(st, t_hit=4.0, r=1.0)  # R0 stays 1 = 3 cells
        n, opts = 4, ("--scale", 3)
    res = run_all(hdmd, tmp_path, st, n, methods=[("allpairs",), ("generalized", *opts)], dump=False,
                  timeout=15)
    enginerun.compare_logs(res[0].log, res[1].log)
    enginerun.check_log_consistency(res[1], n)


def test_contact_at_the_farthest_vertices(hdmd, tmp_path):
    """Paper eq. (1) takes L_max >= R + R0 (not >): a small disk touching a
    large one when the sum of radii equals the distance between the farthest
    vertices of their centre cells.  Large disk (R = 4.505) at the lower-left
    corner of its cell, small disk (R0 = 0.495) a hair inside the upper-right
    corner of the cell at offset (2, 3): Lmax = 5 = R + R0.  They approach, so
    the collision is due at once; every method must process it."""
    L = 40.0
    R, r0 = 4.505, 0.495
    eps = 1e-13
    xa, ya = 10.0, 10.0
    xb, yb = 13.0 - eps, 14.0 - eps
    d = math.hypot(xb - xa, yb - ya)
    assert d <= R + r0 and (R + r0 - d) / (R + r0) < 1e-12
    st = states.make_state(L, L, [xa, xb], [ya, yb], [R, r0], vx=[0.3, -1.0], vy=[0.4, -0.2])
    st = _with_bystanders(st, t_hit=5.0)
    for res in run_all(hdmd, tmp_path, st, 2):
        t, p = res.events()
        assert tuple(p[0]) == (0, 1) and t[0] == 0.0, res.args
        enginerun.check_log_consistency(res, 2)


# Was an engine bug (rectangular cells: Eq. (1) tight along the longer side);
# fixed by dilating N by one cell for hx != hy (geometry/cells.c).
def test_rectangular_cells_large_pair(hdmd, tmp_path):
    """Box 40 x 40.41 at scale 1: cells 1 x 1.01025.  A (D = 9.1) at rest at
    y = 29.3 (cell row 29), B (D = 9.1) rising from y = 19.5 (row 19) meets it
    at t = 0.7 while still in row 19; a pair of small disks (R0 = 0.3) meets
    at t = 0.702 elsewhere.  tests/c/test_geometry.c finds the same failure
    (D_A = D_B = 9.1, offset (0, -10)) in its rectangular configuration."""
    st = states.make_state(40.0, 40.41, [20.5, 20.5, 2.5, 4.504], [29.3, 19.5, 5.0, 5.0],
                           [4.55, 4.55, 0.3, 0.3], vx=[0, 0, 1, -1], vy=[0, 1, 0, 0],
                           mass=[1, 1, 1, 1])
    res = run_all(hdmd, tmp_path, st, 2, methods=[("allpairs",), ("generalized",), ("hgrid",)])
    for r in res[1:]:
        enginerun.compare_logs(res[0].log, r.log)
    for r in res:
        enginerun.check_log_consistency(r, 2)


def _sparse_scene():
    """D_B = 18 at rest; D_A = 2 at rest at centre-cell offset (-9, 0) from B,
    0.006 from contact; a small disk (R0 = 0.495) knocks A into B at t = 0.5.
    With the paper's sparse hosts the host of B that A should read is A's own
    centre cell, in A's interior, which A never scans (geometry/cells.c); B is
    at rest and never rescans, so the collision (due at t = 0.528) is only
    found at t = 5.05 when A crosses a cell -- and then processed in the past."""
    B = np.array([30.98, 30.98])
    A = np.array([21.02, 30.02])
    u = (B - A) / np.linalg.norm(B - A)
    C = A - u * (1.0 + 0.495 + 0.5)
    return states.make_state(60.0, 60.0, [B[0], A[0], C[0]], [B[1], A[1], C[1]], [9.0, 1.0, 0.495],
                             vx=[0, 0, u[0]], vy=[0, 0, u[1]])


def test_dense_and_symmetric_hosts_find_the_sparse_case(hdmd, tmp_path):
    res = run_all(hdmd, tmp_path, _sparse_scene(), 2,
                  methods=[("allpairs",), ("generalized",), ("generalized", "--crossing-scan", "forward"),
                           ("generalized", "--hosts", "dense"), ("generalized", "--hosts", "symmetric"),
                           ("generalized", "--hosts", "symmetric", "--crossing-scan", "forward"), ("hgrid",),
                           ("hgrid", "--levels", 2)])
    for r in res:
        enginerun.compare_logs(res[0].log, r.log)
        enginerun.check_log_consistency(r, 2)
    t, p = res[0].events()
    assert [tuple(q) for q in p] == [(1, 2), (0, 1)]


@pytest.mark.xfail(strict=True, reason=(
    "known: the paper's sparse host rule (--hosts sparse) breaks the sec. 1 invariant "
    "(D_A = 2, D_B = 18, offset (9, 0), R0 = 0.495); the collision is found 4.5 time units late"))
def test_sparse_hosts_miss_the_documented_case(hdmd, tmp_path):
    res = run_all(hdmd, tmp_path, _sparse_scene(), 2,
                  methods=[("allpairs",), ("generalized", "--hosts", "sparse")])
    enginerun.compare_logs(res[0].log, res[1].log)
    enginerun.check_log_consistency(res[1], 2)


# ----------------------------------------------------- growing disks (issue 13) ---
# --grow G: every method must give the same collision sequence as allpairs
# while the disks grow (dynamics/growth.c): the standard method rebuilds its
# grid, the generalized method its geometries, for the radii at each
# interval's end.  The scenes grow by 10-40 % in NCOLL_GROW collisions.
NCOLL_GROW = 8000
GROW_SCENES = {
    "mono": (lambda: states.mono(1000, 0.4, seed=301), 0.2),
    "huge": (lambda: states.huge(seed=102), 0.05),
    "touching": (lambda: states.touching(seed=103), 0.05),
    "lognormal": (lambda: states.lognormal(1000, seed=302, eta=0.3), 0.1),
    "rectangular": (lambda: states.lognormal(800, seed=303, eta=0.35, aspect=1.03), 0.1),
    "linear": (lambda: _linear(seed=107), 0.05),
}
GROW_VARIANTS = {
    "standard": ("standard",),
    "standard-cf1.5-heap4": ("standard", "--cell-factor", 1.5, "--queue", "heap4"),
    "generalized-s0.5": ("generalized", "--scale", 0.5),
    "generalized-s1": ("generalized",),
    "generalized-s3-recheck": ("generalized", "--scale", 3, "--multiplicity", "recheck"),
    "generalized-s1.7-dense-full": ("generalized", "--scale", 1.7, "--hosts", "dense", "--crossing-scan", "full"),
    "generalized-s1-scalar": ("generalized", "--kernel", "scalar"),
}
_grow_cache = {}


def grow_runs(name, hdmd, outdir):
    if name not in _grow_cache:
        d = outdir / f"grow-{name}"
        d.mkdir()
        make, G = GROW_SCENES[name]
        st = make()
        path = states.write(d / "state.xyz", st)
        jobs = {"allpairs": (hdmd, path, d, "allpairs", "allpairs", NCOLL_GROW, "--grow", G)}
        for v, (method, *opts) in GROW_VARIANTS.items():
            jobs[v] = (hdmd, path, d, v, method, NCOLL_GROW, "--grow", G, *opts)
        _grow_cache[name] = (st, enginerun.run_many(jobs))
    return _grow_cache[name]


GROW_CASES = [(sc, v) for sc in GROW_SCENES for v in GROW_VARIANTS]


@pytest.mark.parametrize("scene,variant", GROW_CASES, ids=[f"{a}-{b}" for a, b in GROW_CASES])
def test_same_sequence_as_allpairs_growing(scene, variant, hdmd, outdir):
    st, runs = grow_runs(scene, hdmd, outdir)
    ref = enginerun.result(runs, "allpairs")
    got = enginerun.result(runs, variant)
    enginerun.compare_logs(ref.log, got.log)
    enginerun.check_log_consistency(got, NCOLL_GROW)
    s = got.summary
    assert s["area_fraction_final"] > 1.05 * states.area_fraction(st), "the scene grew"
    assert s["rescales"] == ref.summary["rescales"] >= 3
    assert s["max_overlap"] <= 1e-9 * 2 * st["radius"].min(), s["max_overlap_pair"]
    assert s["energy_drift_rel"] == pytest.approx(0, abs=1e-12)
    assert s["late_collisions"] == 0
    if variant == "standard" and scene in ("mono", "lognormal"):
        assert s["grid_rebuilds"] > 0
    print(f"{scene} {variant}: {NCOLL_GROW} growing collisions agree; phi {states.area_fraction(st):.3f} -> "
          f"{s['area_fraction_final']:.3f}, {s['rescales']} rescales, {s['grid_rebuilds']} grid rebuilds")
