"""flexarm studies: batch reproductions of the papers' experiments and report code.

Not part of the runtime: the CLI (`flexarm cascade`), the benches and the tests import these
modules; no node, controller, estimator or planner does (test/unit/test_layers.py checks it).
The papers are listed under References in docs/architecture.md.
"""
