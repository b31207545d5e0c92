"""The cell registry (engine/registry/registry.h): 8-byte cells, a slot and a word that holds a
second small disk or the head of a list.

tests/c/test_registry.c drives the registry with random registrations, removals and moves of
small disks and of large disks' host nodes on a 4 x 3 grid crowded with 40 small disks, and
after every operation reads every cell back against a plain model: the same disks, each once,
the encoding of the second word right, and a small disk in a list only where it must be there
(the cell's first slot taken and a host or three small disks in it; otherwise the list would
grow with every host that passes, which cost row 4 x0.88 before the registry settled its
cells), every host node in its cell, the free list's nodes in none; the node array grows
during the run (a pointer held across its realloc would show); and out of memory on purpose
(no node to be had) leaves a cell of two inline disks as it was.  Whole runs with large disks are compared against allpairs in
tests/test_engine_sequence.py; this test finds a lost or doubled registration at the operation
that made it.
"""


def test_registry_matches_its_model(c_unit):
    rc, lines, out = c_unit("test_registry")
    names = {ln.split()[1] for ln in lines}
    assert {"contents", "settled", "hosts", "free_list", "nodes_reused", "oom_keeps_cell"} <= names, out
    assert rc == 0 and not any(" FAIL" in ln for ln in lines), out
