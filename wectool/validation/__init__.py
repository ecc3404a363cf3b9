"""Validation: each model against its independent reference, as one report.

``wectool.validation.references`` loads the published data the project is checked against
(package data in ``wectool/validation/data``, cited in its README); ``wectool.validation.cases``
computes each comparison (model result, reference, error, tolerance); ``python -m
wectool.validation`` writes ``docs/validation.md`` with a table and a figure per case. The
tests assert the same comparisons with the same tolerances.
"""
