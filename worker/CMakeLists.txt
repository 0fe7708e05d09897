# Filled in by the worker work; see the issues.
