import os

os.environ.setdefault("MUJOCO_GL", "egl")
if os.environ.get("PYTEST_XDIST_WORKER"):  # one worker per core (`make test`): two OpenMP threads each would thrash
    os.environ.setdefault("OMP_NUM_THREADS", "1")
