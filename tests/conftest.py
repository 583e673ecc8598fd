import os

os.environ.setdefault("MUJOCO_GL", "egl")
if os.environ.get("PYTEST_XDIST_WORKER"):  # one worker per core (`make test`): two OpenMP threads each would thrash
    os.environ.setdefault("OMP_NUM_THREADS", "1")

#: the slowest test files, longest first (one worker's seconds in session 29: 190, 171, 133, 109, 97, 97, 86,
#: 82). `make test` hands whole files to two workers in collection order; starting with these lets both
#: workers finish together instead of one running a long file alone at the end.
SLOWEST_FIRST = ("test_ray.py", "test_data.py", "test_train_eval.py", "test_pipeline.py", "test_grounding.py",
                 "test_readme.py", "test_web.py", "test_imagine.py")


def pytest_collection_modifyitems(items) -> None:
    rank = {name: i for i, name in enumerate(SLOWEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: each file keeps its own order
