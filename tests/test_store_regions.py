"""The regions a store is read in (one call per variable and region, not
per chunk): they cover every chunk once, in key order, each chunk inside
its region and each region exactly its chunks, at most about the designs
asked for when the chunks allow it."""

import math

import pytest

from islider_rs.store.chunks import blocks, chunk_shape, regions

SHAPES = [(12,), (7,), (6, 2), (4, 6), (3, 4, 5), (3, 7, 5), (2, 3, 4), (5, 4, 3, 2)]


def _size(block) -> int:
    return math.prod(s.stop - s.start for s in block)


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("chunk_size", [1, 2, 3, 5, 40, 1000])
@pytest.mark.parametrize("max_designs", [1, 5, 37, 1 << 20])
def test_regions_partition_the_chunks(shape, chunk_size, max_designs):
    cshape = chunk_shape(shape, chunk_size)
    found = regions(shape, cshape, max_designs)
    assert [b for _, group in found for b in group] == blocks(shape, cshape)
    for region, group in found:
        for b in group:
            assert all(
                r.start <= s.start and s.stop <= r.stop for s, r in zip(b, region, strict=True)
            )
        assert sum(map(_size, group)) == _size(region)  # no design outside a chunk of it
        assert len(group) == 1 or _size(region) <= max(max_designs, _size(group[0]))


def test_other_cuts_are_read_a_chunk_at_a_time():
    shape, cshape = (4, 6), (2, 3)  # not a cut of chunk_shape
    assert [g for _, g in regions(shape, cshape, 1 << 20)] == [[b] for b in blocks(shape, cshape)]
