"""pinarm's benchmarks: ``python -m benchmarks.run [--quick]`` from the repository root.

Each benchmark module (``dynamics``, ``closed_form``, ``batch``, ``scaling``, ``peer``,
``simulation``, ``qp``) has ``run(quick, results_dir) -> Path`` writing ``results/<NAME>.json``
through :mod:`benchmarks.harness` (:func:`~benchmarks.harness.runner`), ``report(data) -> str``
(its RESULTS.md section) and ``main(argv)``.
"""
