# Filled in by the planner work; see the issues.
