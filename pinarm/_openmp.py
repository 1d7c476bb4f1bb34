"""The OpenMP wait policy of Pinocchio's batched algorithms, set before Pinocchio loads.

``pinocchio.rneaInParallel`` / ``abaInParallel`` (:mod:`pinarm.parallel`,
:func:`pinarm.sim.simulate_batch`) run on GNU OpenMP threads, which by default spin between
parallel regions. On a machine whose cores are busy the spinning threads take the cores from the
working ones: measured here at a load average of 7 on 2 cores, ``abaInParallel`` on 1000 Panda
states took 21–30 µs per state with 2 threads against 6–7 µs with 1, and 6–8 µs with 2 threads
waiting passively. A region of a batch lasts milliseconds, so waking sleeping threads costs
nothing measurable. libgomp reads ``OMP_WAIT_POLICY`` once, when it loads (with the first import
of pinocchio): importing pinarm first sets it to ``PASSIVE`` unless the environment already
says otherwise.
"""

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
