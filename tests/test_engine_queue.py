"""The event calendar (engine/queue/calendar.c) against the plain 4-ary heap.

tests/c/test_queue.c drives both structures with the same random updates (ties,
infinities, clumps of equal times that push the calendar's current bucket past its
sorted run into a heap and back, a current bucket read back as an older engine's
checkpoint held it, and a calendar never tuned) and compares every top: the calendar must
give the heap's order, event for event.  Before a width is chosen, the first predictions
of all n disks must not sit in the current bucket (it would grow to n entries: 20 bytes a
disk at the peak at N = 2e6).  The event logs of whole runs under both (`--queue`) are compared in
tests/test_engine_sequence.py; this test finds a wrong order long before a run would.  The peek of the deep look-ahead
(queue.h hdmd_queue_soon: the next bucket's two earliest disks, as the walkers saw them) is
a hint the logs cannot check, so it is checked here, at every bucket end; so is the walk
(queue.h hdmd_queue_walk_half, half of four walkers a step an event, as the deep look-ahead
steps it): a bucket's disks must have been reached before it is due.
"""


def test_calendar_gives_the_heaps_order(c_unit):
    rc, lines, out = c_unit("test_queue")
    names = {ln.split()[1] for ln in lines}
    assert {"few_per_bucket", "wide_per_bucket", "wider_buckets", "clumps_past_the_run", "wide_and_clumps",
            "infinities", "tiny", "never_tuned", "peek", "walk"} <= names, out
    # queue.h's invariants, as hdmd_queue_broken checks them for the debug build and a
    # checkpoint's restore: each kind of damage is named
    assert {"damage_width", "damage_inverse_width", "damage_current_bucket_late", "damage_current_bucket_early",
            "damage_year_end", "damage_list_count", "damage_overflow_count", "damage_list_event_moved",
            "damage_overflow_event_due", "damage_current_entry_late", "damage_run_order", "damage_partner",
            "damage_list_link", "damage_current_bucket_far", "damage_beyond_any_calendar"} <= names, out
    assert rc == 0 and not any(" FAIL" in ln for ln in lines), out
