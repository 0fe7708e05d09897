# Filled in by the learner work; see the issues.
