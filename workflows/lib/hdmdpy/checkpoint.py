"""The checkpoint container, taken apart and put back together from Python
(docs/INTERFACE.md, "Checkpoints"; the engine's own reader and writer are
engine/io/checkpoint.c).  A file is two header lines, then the payload: its
sections, each a 16-byte NUL-padded name, an 8-byte little-endian length and
that many bytes; the second header line gives the sections' count, the
payload's length and its FNV-1a 64 checksum.  For tests that damage a file in
ways the checksum cannot see (a wrong writer, a hand edit)."""


def header_payload(raw):
    """(the two header lines, the payload) of a checkpoint's bytes."""
    k = raw.index(b"\n", raw.index(b"\n") + 1) + 1
    return raw[:k], raw[k:]


def split(raw):
    """(header, [[name, bytes], ...]) of a checkpoint's bytes; names without
    their NUL padding.  A payload that ends inside a section's name or length
    ends the list there."""
    head, p = header_payload(raw)
    out, at = [], 0
    while at + 24 <= len(p):
        n = int.from_bytes(p[at + 16:at + 24], "little")
        out.append([p[at:at + 16].rstrip(b"\0"), p[at + 24:at + 24 + n]])
        at += 24 + n
    return head, out


def fnv1a64(data):
    h = 14695981039346656037
    for c in data:
        h = ((h ^ c) * 1099511628211) % 2 ** 64
    return h


def join(head, sections, fix_header=True):
    """The checkpoint's bytes with these sections and its checksum made right;
    with fix_header=False the header's section count and payload length stay
    as they were (the checksum is always made right)."""
    pay = b"".join(name[:16].ljust(16, b"\0") + len(b).to_bytes(8, "little") + b for name, b in sections)
    lines = head.decode().split("\n")
    f = dict(kv.split("=", 1) for kv in lines[1].split())
    if fix_header:
        f["sections"], f["payload_bytes"] = str(len(sections)), str(len(pay))
    f["fnv1a64"] = f"{fnv1a64(pay):016x}"
    lines[1] = " ".join(f"{k}={v}" for k, v in f.items())
    return "\n".join(lines).encode() + pay
