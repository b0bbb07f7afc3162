import numpy as np
import pytest

import islider_rs as isl


def random_designs(n: int, seed: int = 0) -> list[isl.Params]:
    """n random feasible designs around the paper's (rejection sampling)."""
    rng = np.random.default_rng(seed)
    out: list[isl.Params] = []
    while len(out) < n:
        kw = dict(
            l1=rng.uniform(0.04, 0.09),
            l2=rng.uniform(0.03, 0.07),
            l3=rng.uniform(0.03, 0.07),
            ls=rng.uniform(0.05, 0.10),
            m1=rng.uniform(0.5, 2.0),
            m2=rng.uniform(0.1, 0.5),
            m3=rng.uniform(0.1, 0.5),
            m4=rng.uniform(1.0, 4.0),
            ms=rng.uniform(0.2, 0.8),
            k=rng.uniform(0.0, 300.0),
            mu=rng.uniform(0.0, 0.2),
        )
        big_l = kw["l2"] + kw["l3"] + kw["ls"]
        kw["d"] = rng.uniform(max(big_l - 2 * kw["l1"], kw["l2"] + kw["l3"]), big_l)
        kw["e"] = rng.uniform(max(big_l - 2 * kw["l1"], 1e-3), min(kw["d"], big_l))
        try:
            out.append(isl.Params(**kw))
        except ValueError:
            continue
    return out


@pytest.fixture(scope="session")
def designs() -> list[isl.Params]:
    return random_designs(200)
