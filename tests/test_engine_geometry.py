"""The generalized cell method's cell geometry (engine/geometry/cells.c).

* The paper's Fig. 2 case, D = 22 (R0 = 0.495, unit cells), read from
  `hdmd geometry --out g.json`: neighbour, host, interior and projection
  cells have the D4 symmetry of the disk; H is a subset of N; every N cell
  lies within one cell (Chebyshev) of a host; the 3x3 block around every
  host lies in N u I (immersion); forward projections are
  { c in N : c + e not in N } (backward: c - e); N follows Eq. (1) and I is
  { Lmax < R + R0 }.
* The symmetric rule (the default): the paper's sparse hosts, and N exactly
  the cells within one cell (Chebyshev) of a host, so that "A sees a host of
  B" is symmetric; host counts for D = 2, 9.1, 11, 18, 22, 25.
* REPLICATION.md sec. 1's invariant, checked exhaustively in C
  (tests/c/test_geometry.c, linked against engine/build/double/libhdmd.a):
  for all pairs of diameters -- on a grid, and on every piece of the
  continuum between the breakpoints where the geometry changes -- and every
  centre-cell offset at which the two can touch, each sees a host of the
  other.  It must hold for the symmetric and the dense hosts, and for the
  symmetric ones visibility must be symmetric at every offset; for the
  paper's sparse hosts it is known to fail in rare cases, and the counts are
  printed (run pytest with -s to see them).
"""
import json
import math
import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
DIRS = {"px": (1, 0), "mx": (-1, 0), "py": (0, 1), "my": (0, -1)}


def geometry(hdmd, tmp_path, *args):
    out = tmp_path / f"g{abs(hash(args))}.json"
    subprocess.run([hdmd, "geometry", *map(str, args), "--out", str(out)], check=True,
                   capture_output=True, text=True)
    g = json.loads(out.read_text())
    sets = {k: {tuple(c) for c in v} for k, v in g.items() if isinstance(v, list)}
    for k, v in g.items():
        if isinstance(v, list):
            assert len(sets[k]) == len(v), f"{k} lists a cell twice"
    return g, sets


def lminmax(m, n, hx=1.0, hy=1.0):
    gx = max(abs(m) - 1, 0) * hx
    gy = max(abs(n) - 1, 0) * hy
    fx = (abs(m) + 1) * hx
    fy = (abs(n) + 1) * hy
    return math.hypot(gx, gy), math.hypot(fx, fy)


D4 = {
    "identity": lambda m, n: (m, n),
    "rot90": lambda m, n: (-n, m),
    "rot180": lambda m, n: (-m, -n),
    "rot270": lambda m, n: (n, -m),
    "flip_x": lambda m, n: (-m, n),
    "flip_y": lambda m, n: (m, -n),
    "diag": lambda m, n: (n, m),
    "antidiag": lambda m, n: (-n, -m),
}


def image_dir(op, d):
    """The direction that direction d becomes under the symmetry op."""
    v = D4[op](*DIRS[d])
    return next(k for k, e in DIRS.items() if e == v)


@pytest.fixture(params=["symmetric", "dense", "sparse"])
def fig2(request, hdmd, tmp_path):
    g, s = geometry(hdmd, tmp_path, "--diameter", 22, "--hosts", request.param)
    return request.param, g, s


def test_fig2_symmetry(fig2):
    policy, g, s = fig2
    assert not g["small"]
    for op, f in D4.items():
        for key in ("neighbour", "host", "interior"):
            assert {f(*c) for c in s[key]} == s[key], f"{policy}: {key} not invariant under {op}"
        for kind in ("forward", "backward"):
            for d in DIRS:
                img = {f(*c) for c in s[f"{kind}_{d}"]}
                assert img == s[f"{kind}_{image_dir(op, d)}"], f"{policy}: {kind}_{d} under {op}"


def test_fig2_roles(fig2):
    policy, g, s = fig2
    N, H, I = s["neighbour"], s["host"], s["interior"]
    R, R0 = 11.0, 0.495
    assert H and H <= N, "hosts are neighbour cells"
    assert not (N & I)
    assert (0, 0) in I, "a D = 22 disk covers its centre cell"
    for (m, n) in N:
        assert any((m + a, n + b) in H for a in (-1, 0, 1) for b in (-1, 0, 1)), \
            f"{policy}: neighbour cell {(m, n)} has no host within one cell"
    for (m, n) in H:
        block = {(m + a, n + b) for a in (-1, 0, 1) for b in (-1, 0, 1)}
        assert block <= N | I, f"{policy}: host {(m, n)} is not immersed: {sorted(block - N - I)}"
    # Eq. (1) and the interior, with the paper's numbers; the symmetric rule
    # reads the interior cells next to its hosts as well
    K = 16
    for m in range(-K, K + 1):
        for n in range(-K, K + 1):
            lmin, lmax = lminmax(m, n)
            if lmin < R + 0.5 and lmax >= R + R0:
                assert (m, n) in N, f"Eq. (1) cell {(m, n)} missing from N"
            if policy == "symmetric":
                assert ((m, n) in I | N) == (lmax < R + R0 or (m, n) in N), f"interior rule at {(m, n)}"
                assert ((m, n) in I) <= (lmax < R + R0), f"interior rule at {(m, n)}"
            else:
                assert ((m, n) in I) == (lmax < R + R0), f"interior rule at {(m, n)}"
            if (m, n) in N and not lmin < R + 0.5:
                assert any((m + a, n + b) in H for a in (-1, 0, 1) for b in (-1, 0, 1))
    # N is an annulus: its size grows with R, not R^2
    assert len(N) < 0.5 * (len(N) + len(I))
    print(f"D=22 {policy}: |N|={len(N)} |H|={len(H)} |I|={len(I)} |forward_px|={len(s['forward_px'])}")


def near_hosts(H):
    return {(m + a, n + b) for (m, n) in H for a in (-1, 0, 1) for b in (-1, 0, 1)}


def test_fig2_host_counts(fig2):
    """The issue's targets for D = 22: at most 40 hosts (the symmetric rule
    has the paper's 32), against 88 dense."""
    policy, g, s = fig2
    assert len(s["host"]) == {"symmetric": 32, "dense": 88, "sparse": 32}[policy]
    if policy == "symmetric":
        assert s["neighbour"] == near_hosts(s["host"]), "N is the cells within one cell of a host"


@pytest.mark.parametrize("diameter", [2, 9.1, 11, 18, 22, 25])
def test_symmetric_rule_is_the_sparse_cover_read_one_cell_around(diameter, hdmd, tmp_path):
    """Same hosts as the paper's greedy cover; N = H dilated by one cell,
    which is Eq. (1)'s N plus the interior cells next to a host."""
    counts = {}
    for policy in ("symmetric", "dense", "sparse"):
        g, s = geometry(hdmd, tmp_path, "--diameter", diameter, "--hosts", policy)
        assert g["hosts"] == policy
        counts[policy] = s
    sym, sp = counts["symmetric"], counts["sparse"]
    assert sym["host"] == sp["host"]
    assert sym["neighbour"] == near_hosts(sym["host"])
    assert sp["neighbour"] <= sym["neighbour"] <= sp["neighbour"] | sp["interior"]
    assert sym["interior"] == sp["interior"] - sym["neighbour"]
    print(f"D={diameter}: hosts symmetric {len(sym['host'])}, dense {len(counts['dense']['host'])}, "
          f"paper {len(sp['host'])}; |N| symmetric {len(sym['neighbour'])}, "
          f"Eq. (1) {len(sp['neighbour'])}")


def test_default_hosts_are_symmetric(hdmd, tmp_path):
    g, _ = geometry(hdmd, tmp_path, "--diameter", 22)
    assert g["hosts"] == "symmetric"


def test_fig2_projections(fig2):
    policy, g, s = fig2
    N = s["neighbour"]
    for d, (ex, ey) in DIRS.items():
        fwd = {(m, n) for (m, n) in N if (m + ex, n + ey) not in N}
        bwd = {(m, n) for (m, n) in N if (m - ex, n - ey) not in N}
        assert s[f"forward_{d}"] == fwd, f"forward_{d}"
        assert s[f"backward_{d}"] == bwd, f"backward_{d}"
        # moving the centre by e: new N = (old N - e) ; the forward cells are
        # exactly what the move adds, the backward ones what it drops
        new_in_old_frame = {(m + ex, n + ey) for (m, n) in N}
        assert {(m + ex, n + ey) for (m, n) in s[f"forward_{d}"]} == new_in_old_frame - N
        assert s[f"backward_{d}"] == N - new_in_old_frame
        # two arcs enter: the leading outer edge and, from the interior, the
        # trailing inner edge; either way a small part of N
        outer = {c for c in s[f"forward_{d}"] if (c[0] + ex, c[1] + ey) not in s["interior"]}
        assert outer and all(c[0] * ex + c[1] * ey > 0 for c in outer), f"forward_{d}: outer arc"
        assert len(s[f"forward_{d}"]) <= 0.3 * len(N)


def test_small_disk_geometry(hdmd, tmp_path):
    g, s = geometry(hdmd, tmp_path, "--diameter", 0.6, "--r0", 0.3)
    assert g["small"]
    block = {(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)}
    assert s["neighbour"] == block and s["host"] == {(0, 0)} and not s["interior"]
    assert s["forward_px"] == {(1, b) for b in (-1, 0, 1)}
    assert s["forward_my"] == {(a, -1) for a in (-1, 0, 1)}


def test_rectangular_cells_have_the_rectangle_symmetry(hdmd, tmp_path):
    g, s = geometry(hdmd, tmp_path, "--diameter", 7.3, "--r0", 0.3, "--cell", 1, "--cell-y", 1.25)
    for op in ("flip_x", "flip_y", "rot180"):
        f = D4[op]
        for key in ("neighbour", "host", "interior"):
            assert {f(*c) for c in s[key]} == s[key], f"{key} under {op}"
    # and N reaches further along x (the short side) than along y
    assert max(m for m, _ in s["neighbour"]) > max(n for _, n in s["neighbour"])


# --------------------------------------------------------------- C program ---
@pytest.fixture(scope="module")
def c_geometry_exe(tmp_path_factory):
    """tests/c/test_geometry.c built against the engine library."""
    subprocess.run(["make", "-s", "-C", str(ROOT / "engine"), "lib"], check=True,
                   capture_output=True, text=True)
    exe = tmp_path_factory.mktemp("cgeom") / "test_geometry"
    subprocess.run(["gcc", "-std=c11", "-O2", "-Wall", "-Wextra", "-Werror",
                    f"-I{ROOT / 'engine' / 'include'}", str(ROOT / "tests" / "c" / "test_geometry.c"),
                    str(ROOT / "engine" / "build" / "double" / "libhdmd.a"), "-lm", "-o", str(exe)],
                   check=True, capture_output=True, text=True)
    return exe


@pytest.mark.slow
def test_symmetric_rule_every_size_up_to_60(c_geometry_exe):
    """Table 1's R0 = 0.495: every piece of the continuum of D in [0.99, 60]
    against every other (about 450 million pair-offsets), both directions;
    about a minute of CPU."""
    proc = subprocess.run([str(c_geometry_exe), "--config", "0.495", "1", "1", "60", "1", "symmetric"],
                          capture_output=True, text=True, timeout=1800, check=True)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("config ")]
    pieces = [dict(re.findall(r"(\w+)=(\S+)", ln)) for ln in lines if "mode=pieces" in ln]
    assert pieces and int(pieces[0]["sizes"]) > 1000
    assert all(int(c["invariant_failures"]) == 0 and int(c["structure_failures"]) == 0 and
               int(c["asymmetric"]) == 0 for c in map(lambda ln: dict(re.findall(r"(\w+)=(\S+)", ln)), lines)), \
        proc.stdout[:3000]
    print(lines)


@pytest.fixture(scope="module")
def c_geometry(c_geometry_exe):
    """Run tests/c/test_geometry.c over every configuration."""
    proc = subprocess.run([str(c_geometry_exe)], capture_output=True, text=True, timeout=900, check=True)
    configs, forward = [], []
    for line in proc.stdout.splitlines():
        if line.startswith("config "):
            configs.append({k: v for k, v in re.findall(r"(\w+)=(\S+)", line)})
            last = configs
        elif line.startswith("forward "):
            forward.append({k: v for k, v in re.findall(r"(\w+)=(\S+)", line)})
            last = forward
        elif line.startswith("example ") and configs:
            last[-1].setdefault("examples", []).append(line)
    totals = {m.group(1): (int(m.group(2)), int(m.group(3)), int(m.group(4))) for m in re.finditer(
        r"total policy=(\w+) structure_failures=(\d+) invariant_failures=(\d+) asymmetric=(\d+)",
        proc.stdout)}
    cases, hosts = {}, {}
    for m in re.finditer(r"case policy=(\w+) D_A=(\S+) D_B=(\S+) .*hosts=(\d+) A_sees_B=(\d) B_sees_A=(\d)",
                         proc.stdout):
        cases[m.group(1, 2, 3)] = (int(m.group(5)), int(m.group(6)))
        hosts[m.group(1, 2, 3)] = int(m.group(4))
    return {"configs": configs, "forward": forward, "totals": totals, "cases": cases, "hosts": hosts,
            "stdout": proc.stdout}


def test_c_grid_covers_what_was_asked(c_geometry):
    cf = [c for c in c_geometry["configs"] if c["policy"] == "dense" and c["mode"] == "grid"]
    r0s = {float(c["r0"]) for c in cf if c["hx"] == c["hy"]}
    assert {0.1, 0.3, 0.495} <= r0s
    assert any(c["hx"] != c["hy"] for c in cf), "a rectangular-cell case"
    main = [c for c in cf if float(c["r0"]) == 0.1 and c["hx"] == c["hy"]][0]
    assert float(main["dmin"]) == pytest.approx(0.2) and float(main["dmax"]) == pytest.approx(30)
    assert int(main["sizes"]) >= 290 and int(main["offsets"]) > 10 ** 7
    # every piece of the continuum, for every policy and configuration
    for pol in ("symmetric", "dense", "sparse"):
        grid = [(c["r0"], c["hx"], c["hy"]) for c in c_geometry["configs"]
                if c["policy"] == pol and c["mode"] == "grid"]
        pieces = [(c["r0"], c["hx"], c["hy"]) for c in c_geometry["configs"]
                  if c["policy"] == pol and c["mode"] == "pieces"]
        assert grid == pieces and len(grid) >= 9, pol
    sym = [c for c in c_geometry["configs"] if c["policy"] == "symmetric" and c["mode"] == "grid"]
    assert sym and all(c["symcheck"] == "1" for c in sym)


@pytest.mark.parametrize("policy", ["symmetric", "dense"])
def test_invariant_holds(policy, c_geometry):
    bad = [c for c in c_geometry["configs"] if c["policy"] == policy and
           (int(c["invariant_failures"]) or int(c["structure_failures"]) or int(c["asymmetric"]))]
    assert not bad, "\n".join(
        f"{c['mode']} r0={c['r0']} cells {c['hx']}x{c['hy']}: {c['invariant_failures']} invariant, "
        f"{c['asymmetric']} asymmetric and {c['structure_failures']} structure failures\n  "
        + "\n  ".join(c.get("examples", []))
        for c in bad)
    assert c_geometry["cases"][(policy, "2", "18")] == (1, 1)
    assert c_geometry["cases"][(policy, "11", "11")] == (1, 1)


def test_forward_scans_against_an_adversary(c_geometry, record_property):
    """Forward-only crossing scans (docs/ENGINE.md): third disks may make
    either disk rescan wherever it does not see the other; no path of
    crossings that pick nothing up may then reach an offset at which the two
    can touch.  Proven for the symmetric rule and required here; the search
    fails for the paper's rule (at touching offsets it does not see: its pair
    invariant), which shows it can fail; for the dense rule the counts are
    recorded (its visibility is not symmetric, but no failing path has been
    found)."""
    fw = {(c["policy"], c["r0"], c["hx"], c["hy"]): c for c in c_geometry["forward"]}
    assert len({k[1:] for k in fw}) >= 4 and {"0.495", "0.1", "0.99"} <= {k[1] for k in fw}
    for key, c in fw.items():
        policy = key[0]
        record_property(f"forward_failing_{'_'.join(key)}", int(c["failing"]))
        if policy == "symmetric":
            assert int(c["failing"]) == 0, "\n".join(c.get("examples", []))
        print(f"forward scans, {policy} r0={c['r0']} cells {c['hx']}x{c['hy']}: {c['failing']} failing "
              f"(pair, quadrants) of {16 * int(c['ordered_pairs'])}, {c['failing_after_crossings']} after crossings")
    assert sum(int(c["failing"]) for k, c in fw.items() if k[0] == "sparse") > 0


def test_documented_cases_fail_for_the_paper_rule(c_geometry):
    """D_A = 2, D_B = 18 at (9, 0): A misses B; D = 11 and 11 at (7, 7): the
    issue's case, neither sees the other (with the 16 hosts of a minimum
    cover); both are seen under the symmetric rule with the same hosts."""
    assert c_geometry["cases"][("sparse", "2", "18")] == (0, 1)
    assert c_geometry["cases"][("sparse", "11", "11")] == (0, 0)
    assert c_geometry["hosts"][("sparse", "11", "11")] == 16
    assert c_geometry["hosts"][("symmetric", "11", "11")] == 16


def test_sparse_hosts_structure_and_failure_counts(c_geometry, record_property):
    """The paper's sparse rule keeps the structure (covering, immersion,
    symmetry of construction) but breaks the pair invariant in rare cases;
    the counts are recorded here, not asserted to stay what they are."""
    sp = [c for c in c_geometry["configs"] if c["policy"] == "sparse"]
    assert sp and all(int(c["structure_failures"]) == 0 for c in sp), \
        "\n".join(c.get("examples", [""])[0] for c in sp if int(c["structure_failures"]))
    lines = []
    for c in sp:
        lines.append(f"sparse {c['mode']} r0={c['r0']} cells {c['hx']}x{c['hy']} D {c['dmin']}..{c['dmax']}: "
                     f"{c['invariant_failures']} failing (pair, offset) of {c['offsets']}")
        record_property(f"sparse_{c['mode']}_failures_r0_{c['r0']}_{c['hx']}x{c['hy']}",
                        int(c["invariant_failures"]))
    print("\n" + "\n".join(lines))
    print("documented case D_A=2 D_B=18 offset (9,0) R0=0.495, sparse: A sees B = %d, B sees A = %d"
          % c_geometry["cases"][("sparse", "2", "18")])
