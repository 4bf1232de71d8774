"""treadsim benchmarks: ``python -m benchmarks`` (see ``benchmarks/README.md``).

Not a test: figures are measured, recorded in ``benchmarks/results/*.json`` and compared
with the targets of issue 6, never asserted.
"""
