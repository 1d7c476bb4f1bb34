"""pinarm's benchmarks: ``pinarm bench [--quick] [--out DIR | --update-results]``.

Each benchmark module (``dynamics``, ``closed_form``, ``batch``, ``scaling``, ``peer``,
``simulation``, ``qp``, and any other built with ``@harness.runner``) has
``run(quick, results_dir, tiny) -> Path`` writing ``<results_dir>/<NAME>.json`` through
:mod:`benchmarks.harness`, ``report(data) -> str`` (its RESULTS.md section) and ``main(argv)``;
:mod:`benchmarks.run` runs them all. ``peer_models`` builds the peers' models of the Panda and
the UR5 for the benchmarks that compare with MuJoCo, Drake and the Robotics Toolbox.
"""
